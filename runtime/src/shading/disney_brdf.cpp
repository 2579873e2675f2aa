// The Disney BRDF (Burley 2012) after disney.brdf of Disney's BRDF explorer, with one-sample
// MIS sampling over its lobes. See svolod/runtime/disney_brdf.h for the formulas.
#include "svolod/runtime/disney_brdf.h"

#include <algorithm>
#include <cmath>

#include "microfacet.h"

namespace svolod::runtime {

namespace {

using shading::Gtr1;
using shading::Gtr2Aniso;
using shading::SchlickWeight;
using shading::Sqr;

Vec3f Mix(Vec3f a, Vec3f b, float t) {
  return a * (1.0f - t) + b * t;
}
float Mix(float a, float b, float t) {
  return a * (1.0f - t) + b * t;
}

// The quantities of disney.brdf that depend on the material only.
struct Prepared {
  Vec3f cdlin, csheen, cspec0;
  float ax = 0, ay = 0;       // GTR2
  float clearcoat_alpha = 0;  // GTR1
};

Prepared Prepare(const DisneyMaterial& m) {
  Prepared p;
  p.cdlin = {m.base_color[0], m.base_color[1], m.base_color[2]};
  // disney.brdf's luminance approximation, used only to isolate hue and saturation.
  const float cdlum = 0.3f * p.cdlin.x + 0.6f * p.cdlin.y + 0.1f * p.cdlin.z;
  const Vec3f ctint = cdlum > 0.0f ? p.cdlin / cdlum : Vec3f{1, 1, 1};
  p.cspec0 =
      Mix(m.specular * 0.08f * Mix(Vec3f{1, 1, 1}, ctint, m.specular_tint), p.cdlin, m.metallic);
  p.csheen = Mix(Vec3f{1, 1, 1}, ctint, m.sheen_tint);
  const float aspect = std::sqrt(1.0f - 0.9f * m.anisotropic);
  const float r2 = Sqr(m.roughness);
  p.ax = std::max(0.001f, r2 / aspect);
  p.ay = std::max(0.001f, r2 * aspect);
  p.clearcoat_alpha = Mix(0.1f, 0.001f, m.clearcoat_gloss);
  return p;
}

// Clearcoat masking: isotropic Smith GGX with alpha 0.25 ("smithG_GGX(NdotV, .25)").
constexpr float kClearcoatGAlpha = 0.25f;

DisneyLobeProbabilities Selection(const DisneyMaterial& m, const Prepared& p, Vec3f wo) {
  const float fo = SchlickWeight(wo.z);
  DisneyLobeProbabilities w;
  w.diffuse = std::max(
      0.0f, (1.0f - m.metallic) * (Luminance(p.cdlin) + m.sheen * Luminance(p.csheen) * fo));
  w.specular = std::max(0.0f, Luminance(Mix(p.cspec0, Vec3f{1, 1, 1}, fo)));
  w.clearcoat = std::max(0.0f, 0.25f * m.clearcoat * Mix(0.04f, 1.0f, fo));
  const float sum = w.diffuse + w.specular + w.clearcoat;
  if (!(sum > 0.0f)) return {0.0f, 1.0f, 0.0f};
  w.diffuse /= sum;
  w.specular /= sum;
  w.clearcoat /= sum;
  return w;
}

Vec3f Eval(const DisneyMaterial& m, const Prepared& p, Vec3f wo, Vec3f wi) {
  if (wo.z <= 0.0f || wi.z <= 0.0f) return {};
  const Vec3f h = Normalize(wi + wo);
  const float cos_d = std::clamp(Dot(wi, h), 0.0f, 1.0f);  // LdotH = VdotH
  const float fl = SchlickWeight(wi.z), fv = SchlickWeight(wo.z);
  const float fh = SchlickWeight(cos_d);

  // Diffuse Fresnel with retro-reflection: 1 at normal incidence, Fd90 at grazing.
  const float fd90 = 0.5f + 2.0f * cos_d * cos_d * m.roughness;
  const float fd = Mix(1.0f, fd90, fl) * Mix(1.0f, fd90, fv);
  // Hanrahan-Krueger-like subsurface; 1.25 roughly preserves the albedo.
  const float fss90 = cos_d * cos_d * m.roughness;
  const float fss = Mix(1.0f, fss90, fl) * Mix(1.0f, fss90, fv);
  const float ss = 1.25f * (fss * (1.0f / (wi.z + wo.z) - 0.5f) + 0.5f);
  const Vec3f diffuse = p.cdlin * ((1.0f / kPi) * Mix(fd, ss, m.subsurface));
  const Vec3f sheen = p.csheen * (fh * m.sheen);

  // Anisotropic GTR2 specular; the two Smith terms carry the 1 / (4 cos_i cos_o).
  const float ds = Gtr2Aniso(h, p.ax, p.ay);
  const Vec3f fs = Mix(p.cspec0, Vec3f{1, 1, 1}, fh);
  const float gs =
      shading::SmithG1GgxOver2Cos(wi, p.ax, p.ay) * shading::SmithG1GgxOver2Cos(wo, p.ax, p.ay);

  // Clearcoat: GTR1, IOR 1.5 (F0 = 0.04), fixed masking roughness.
  const float dr = Gtr1(h.z, p.clearcoat_alpha);
  const float fr = Mix(0.04f, 1.0f, fh);
  const float gr = shading::SmithG1GgxOver2Cos(wi, kClearcoatGAlpha, kClearcoatGAlpha) *
                   shading::SmithG1GgxOver2Cos(wo, kClearcoatGAlpha, kClearcoatGAlpha);

  return (diffuse + sheen) * (1.0f - m.metallic) + fs * (gs * ds) +
         Vec3f{1, 1, 1} * (0.25f * m.clearcoat * gr * fr * dr);
}

float Pdf(const Prepared& p, const DisneyLobeProbabilities& w, Vec3f wo, Vec3f wi) {
  if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
  const Vec3f h = Normalize(wi + wo);
  const float wo_h = Dot(wo, h);
  if (!(wo_h > 0.0f)) return 0.0f;
  float pdf = 0.0f;
  if (w.diffuse > 0.0f) pdf += w.diffuse * wi.z / kPi;
  if (w.specular > 0.0f) {
    // Visible normals: D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z).
    pdf +=
        w.specular * shading::SmithG1Ggx(wo, p.ax, p.ay) * Gtr2Aniso(h, p.ax, p.ay) / (4.0f * wo.z);
  }
  if (w.clearcoat > 0.0f) {
    // Half-vector density D(h) cos(theta_h) times the reflection Jacobian 1 / (4 wo.h).
    pdf += w.clearcoat * Gtr1(h.z, p.clearcoat_alpha) * h.z / (4.0f * wo_h);
  }
  return pdf;
}

}  // namespace

DisneyLobeProbabilities DisneyLobeSelection(const DisneyMaterial& m, Vec3f wo) {
  return Selection(m, Prepare(m), wo);
}

Vec3f DisneyEval(const DisneyMaterial& m, Vec3f wo, Vec3f wi) {
  return Eval(m, Prepare(m), wo, wi);
}

float DisneyPdf(const DisneyMaterial& m, Vec3f wo, Vec3f wi) {
  if (wo.z <= 0.0f) return 0.0f;
  const Prepared p = Prepare(m);
  return Pdf(p, Selection(m, p, wo), wo, wi);
}

std::optional<DisneySample> SampleDisney(const DisneyMaterial& m, Vec3f wo, float u_lobe, Vec2f u) {
  if (wo.z <= 0.0f) return std::nullopt;
  const Prepared p = Prepare(m);
  const DisneyLobeProbabilities w = Selection(m, p, wo);
  DisneySample s;
  // Pick the lobe; rounding can leave u_lobe past the last interval, which then goes to the
  // last lobe of positive probability.
  const bool only_diffuse = w.specular <= 0.0f && w.clearcoat <= 0.0f;
  if (u_lobe < w.diffuse || only_diffuse) {
    s.lobe = DisneyLobe::kDiffuse;
    s.wi = shading::SampleCosineHemisphere(u);
  } else {
    Vec3f h;
    if (u_lobe < w.diffuse + w.specular || w.clearcoat <= 0.0f) {
      s.lobe = DisneyLobe::kSpecular;
      h = shading::SampleGgxVisibleNormal(wo, p.ax, p.ay, u);
    } else {
      s.lobe = DisneyLobe::kClearcoat;
      h = shading::SampleGtr1(p.clearcoat_alpha, u);
    }
    if (!(Dot(wo, h) > 0.0f)) return std::nullopt;  // the mirrored wi would be below
    s.wi = shading::Reflect(wo, h);
  }
  if (!(s.wi.z > 0.0f)) return std::nullopt;
  s.pdf = Pdf(p, w, wo, s.wi);
  if (!(s.pdf > 0.0f) || !std::isfinite(s.pdf)) return std::nullopt;
  s.f = Eval(m, p, wo, s.wi);
  return s;
}

DisneyMaterial MaterialFromBrdf(const format::DisneyParams& b) {
  DisneyMaterial m;
  static_cast<format::DisneyParams&>(m) = b;
  return m;
}

}  // namespace svolod::runtime
