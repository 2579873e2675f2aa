// The Disney "principled" BRDF (Burley 2012, "Physically Based Shading at Disney", SIGGRAPH
// 2012 course notes), exactly as the reference implementation disney.brdf of Disney's BRDF
// explorer (github.com/wdas/brdf), with importance sampling. These are the ten parameters the
// baker averages per voxel (paper section 4, "BRDF parameters").
//
// Conventions (pbrt style): every direction is in the LOCAL shading frame, z = shading normal,
// x = tangent (the axis of the roughness ax for anisotropy), y = bitangent; wo (towards the
// viewer) and wi (towards the light) both point away from the surface and are unit length.
//
// The lobes, with h = normalize(wo + wi), cos_d = wi.h (theta_d of Burley 2012), F(c) the
// Schlick weight (1 - c)^5 and Cdlin = base_color (taken as linear: disney.brdf's mon2lin gamma
// decode belongs to its UI, a renderer's colours are already linear):
//   diffuse    (1/pi) Cdlin mix(Fd, ss, subsurface) (1 - metallic), with the retro-reflective
//              Fd = mix(1, Fd90, F(wi.z)) mix(1, Fd90, F(wo.z)), Fd90 = 0.5 + 2 roughness cos_d^2
//              (Burley 2012, "diffuse model details") and the Hanrahan-Krueger-like subsurface
//              ss = 1.25 (Fss (1 / (wi.z + wo.z) - 0.5) + 0.5), Fss90 = roughness cos_d^2.
//   sheen      F(cos_d) sheen mix(1, Ctint, sheen_tint) (1 - metallic).
//   specular   D_GTR2aniso(h) Fs G(wo, wi) / (4 wi.z wo.z), aspect = sqrt(1 - 0.9 anisotropic),
//              ax = max(0.001, roughness^2 / aspect), ay = max(0.001, roughness^2 aspect),
//              Fs = mix(Cspec0, 1, F(cos_d)),
//              Cspec0 = mix(specular 0.08 mix(1, Ctint, specular_tint), Cdlin, metallic),
//              G = separable Smith GGX G1(wo) G1(wi) with the same ax, ay.
//   clearcoat  0.25 clearcoat D_GTR1(h) Fr Gr / (4 wi.z wo.z), alpha = mix(0.1, 0.001,
//              clearcoat_gloss), Fr = mix(0.04, 1, F(cos_d)), Gr = Smith GGX with alpha 0.25.
// Ctint = Cdlin / lum(Cdlin) with disney.brdf's lum = 0.3 r + 0.6 g + 0.1 b (1 when lum = 0).
//
// Every lobe is symmetric in wo and wi, so the BRDF is reciprocal. It is not energy conserving
// by construction: the clearcoat and the specular are added on top of the diffuse, and the
// retro-reflective diffuse reflects more than Lambert at grazing angles for rough surfaces
// (tests/test_disney_brdf.cpp measures the white-furnace albedo).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "svolod/format/records.h"
#include "svolod/runtime/math.h"

namespace svolod::runtime {

// How much of a surface is there (baker::AlphaMode, from glTF alphaMode and MTL d / map_d):
// where a triangle has no coverage, RenderScene's rays pass through it (an Embree filter).
enum class AlphaMode : std::uint8_t {
  kOpaque,  // every ray hits
  kMask,    // a ray hits where alpha >= alpha_cutoff
  kBlend,   // stochastic transparency: a ray hits with probability alpha
};

// The parameters of Burley 2012 (format/disney_params.h), and what a surface has besides.
// `emission` is not a BRDF parameter: the radiance the surface emits (linear RGB, >= 0), the same
// in every direction and on both sides (a two-sided diffuse emitter, like the path tracer's
// two-sided shading). The BRDF functions below ignore it; RenderScene makes emissive triangles
// lights. Neither is the coverage (alpha_mode, alpha, alpha_cutoff), which decides whether a ray
// meets the surface.
struct DisneyMaterial : format::DisneyParams {
  Vec3f emission{0, 0, 0};
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha = 1;
  float alpha_cutoff = 0.5f;
};

// A material of these parameters, nothing emitted, opaque: an SVO hit's (SvoObject::ShadingAt's
// filtered parameters; the three the file does not store are at their defaults).
DisneyMaterial MaterialFromBrdf(const format::DisneyParams& b);

// Texture files that modulate a DisneyMaterial on textured triangles (RenderScene::AddTriangles
// with corner UVs), with the baker's conventions (baker/include/svolod/baker/material.h): empty
// paths mean "none"; UVs are OBJ style (v up, (0, 0) the image's bottom-left), wrapping periodic;
// integer-format (8/16-bit) files are sRGB encoded and linearized, float files are linear.
struct DisneyTextures {
  std::string base_color;  // RGB, multiplies base_color
  std::string roughness;   // first channel replaces roughness
  std::string metallic;    // first channel replaces metallic
  // glTF packs both in one texture: green multiplies roughness, blue multiplies metallic.
  std::string metallic_roughness;
  std::string emission;  // RGB, multiplies emission; a textured emitter is sampled by its power
  // Coverage, multiplies alpha: the file's alpha channel (none: opaque), or with
  // alpha_from_first_channel its first channel when it has no alpha channel.
  std::string alpha;
  bool alpha_from_first_channel = false;
};

// The lobes SampleDisney chooses between (DisneySample::lobe).
enum class DisneyLobe : std::uint8_t {
  kDiffuse,    // diffuse + subsurface + sheen, cosine sampled
  kSpecular,   // GTR2, visible normals sampled
  kClearcoat,  // GTR1, half vector sampled
};

// One sampled direction. f = DisneyEval(m, wo, wi) and pdf = DisneyPdf(m, wo, wi), the density
// of the whole one-sample mixture (not of the chosen lobe alone), so f wi.z / pdf is an
// unbiased estimator and pdf can be used for MIS against light sampling.
struct DisneySample {
  Vec3f wi;
  Vec3f f;
  float pdf = 0;
  DisneyLobe lobe = DisneyLobe::kDiffuse;
};
// Probabilities with which SampleDisney picks each lobe for a given wo; they sum to 1.
// They approximate each lobe's directional albedo:
//   diffuse   (1 - metallic) (lum(Cdlin) + sheen lum(Csheen) F(wo.z))
//   specular  lum(mix(Cspec0, 1, F(wo.z)))
//   clearcoat 0.25 clearcoat mix(0.04, 1, F(wo.z))
// with lum the Rec. 709 luminance; a lobe whose BRDF is identically 0 gets probability 0
// (diffuse when metallic = 1 or its colours are black, clearcoat when clearcoat = 0). When all
// three weights are 0 (a black metal seen at normal incidence), the specular lobe gets 1.
struct DisneyLobeProbabilities {
  float diffuse = 0, specular = 0, clearcoat = 0;
};
DisneyLobeProbabilities DisneyLobeSelection(const DisneyMaterial& m, Vec3f wo);

// The BRDF value f(wo, wi), without the cosine; 0 when wo.z <= 0 or wi.z <= 0.
Vec3f DisneyEval(const DisneyMaterial& m, Vec3f wo, Vec3f wi);

// The solid-angle density with which SampleDisney produces wi:
//   p(wi) = P_d wi.z / pi + P_s G1(wo) D_GTR2(h) / (4 wo.z) + P_c D_GTR1(h) h.z / (4 wo.h)
// with the probabilities of DisneyLobeSelection; 0 when wo.z <= 0 or wi.z <= 0. It integrates to
// less than 1 over the hemisphere where the specular or clearcoat reflection of a sampled
// microfacet normal falls below the horizon (SampleDisney then returns nullopt).
float DisneyPdf(const DisneyMaterial& m, Vec3f wo, Vec3f wi);

// Samples wi: u_lobe in [0, 1) picks the lobe, u in [0, 1)^2 the direction within it (cosine-
// weighted hemisphere for the diffuse and sheen, Heitz 2018 visible-normal sampling of GTR2 for
// the specular, Burley 2012's half-vector sampling of GTR1 for the clearcoat). nullopt when
// wo.z <= 0 or the sampled direction is below the horizon.
std::optional<DisneySample> SampleDisney(const DisneyMaterial& m, Vec3f wo, float u_lobe, Vec2f u);

}  // namespace svolod::runtime
