// Wavefront MTL (Paul Bourke's "MTL material format", plus the PBR extension keys of Exocortex's
// proposal as tinyobjloader reads them) mapped to Disney parameters; the mapping is in import.h.
// OpenMesh's MTL reader keeps only Kd, Ka, Ks, d and map_Kd, so the file is read here.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "import_internal.h"

namespace svolod::baker::import {
namespace {

bool ParseFloat(std::string_view token, float& value) {
  return ParseNumber(token, value) && std::isfinite(value);
}

float Clamp01(float x) {
  return std::clamp(x, 0.0f, 1.0f);
}

// A texture statement: "map_Xx [-option args...] file name". Only the options that change the
// height range are kept; the file name is the rest of the line (names may contain blanks).
struct TextureStatement {
  std::string file;
  float bump_multiplier = 1;             // -bm
  float range_base = 0, range_gain = 1;  // -mm base gain
  bool has_bm = false, has_mm = false;
};

class MtlReader {
 public:
  explicit MtlReader(const std::filesystem::path& path) : path_(path), dir_(path.parent_path()) {}

  std::vector<Material> Run() {
    ForEachStatement(path_, [&](std::size_t line, std::string_view keyword, std::string_view rest) {
      line_number_ = line;
      std::string key(keyword);
      // Exporters differ in case ("map_bump", "Map_Kd"); the keys are unambiguous without it.
      std::transform(key.begin(), key.end(), key.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (key == "newmtl") {
        Finish();
        current_ = Material{};
        current_.name = std::string(Trim(rest));
        in_material_ = true;
        has_pr_ = false;
        has_ns_ = false;
        bump_ = disp_ = TextureStatement{};
        return;
      }
      if (!in_material_) return;  // statements before the first newmtl belong to nothing
      Statement(key, rest);
    });
    Finish();
    return std::move(materials_);
  }

 private:
  [[noreturn]] void FailHere(const std::string& problem) const {
    Fail(path_, "line " + std::to_string(line_number_) + ": " + problem);
  }

  float Scalar(std::string_view rest, const std::string& key) const {
    float value = 0;
    if (!ParseFloat(NextToken(rest), value)) FailHere("malformed '" + key + "'");
    return value;
  }

  // "Kd r g b"; a single value means grey. The "spectral" and "xyz" forms are not supported.
  // Clamped to [0, 1], or with clamp = false (radiance) only to >= 0.
  void Color(std::string_view rest, const std::string& key, float out[3], bool clamp = true) const {
    float rgb[3];
    int n = 0;
    for (std::string_view t = NextToken(rest); !t.empty() && n < 3; t = NextToken(rest), ++n)
      if (!ParseFloat(t, rgb[n])) FailHere("malformed '" + key + "' (only r g b is supported)");
    if (n == 0) FailHere("malformed '" + key + "'");
    for (int c = 0; c < 3; ++c) {
      const float x = rgb[n == 3 ? c : 0];
      out[c] = clamp ? Clamp01(x) : std::max(0.0f, std::isfinite(x) ? x : 0.0f);
    }
  }

  TextureStatement Texture(std::string_view rest, const std::string& key) const {
    TextureStatement t;
    for (;;) {
      std::string_view probe = rest;
      const std::string_view token = NextToken(probe);
      if (token.size() < 2 || token.front() != '-' ||
          std::isdigit(static_cast<unsigned char>(token[1])))
        break;
      rest = probe;
      // Numeric options take up to 3 numbers (-o -s -t) or exactly 1 or 2; the rest take one word.
      const std::string option(token.substr(1));
      std::size_t max_numbers = 1;
      if (option == "o" || option == "s" || option == "t") max_numbers = 3;
      if (option == "mm") max_numbers = 2;
      const bool numeric = option == "o" || option == "s" || option == "t" || option == "mm" ||
                           option == "bm" || option == "boost" || option == "texres";
      float numbers[3] = {0, 0, 0};
      std::size_t count = 0;
      if (numeric) {
        for (; count < max_numbers; ++count) {
          std::string_view look = rest;
          if (!ParseFloat(NextToken(look), numbers[count])) break;
          rest = look;
        }
        if (count == 0) FailHere("option -" + option + " of '" + key + "' needs a number");
      } else {
        NextToken(rest);  // -blendu on, -clamp off, -imfchan r, -type sphere, -cc on
      }
      if (option == "bm") t.bump_multiplier = numbers[0], t.has_bm = true;
      if (option == "mm" && count == 2)
        t.range_base = numbers[0], t.range_gain = numbers[1], t.has_mm = true;
    }
    const std::string_view file = Trim(rest);
    if (file.empty()) FailHere("'" + key + "' without a file name");
    t.file = ResolveTexturePath(dir_, std::string(file));
    return t;
  }

  void Statement(const std::string& key, std::string_view rest) {
    DisneyParams& p = current_.params;
    MaterialTextures& tex = current_.textures;
    if (key == "kd") {
      Color(rest, key, p.base_color.data());
    } else if (key == "ks") {
      float ks[3];
      Color(rest, key, ks);
      p.specular = (ks[0] + ks[1] + ks[2]) / 3.0f;
    } else if (key == "ns") {
      ns_ = std::max(0.0f, Scalar(rest, key));
      has_ns_ = true;
    } else if (key == "d") {
      current_.alpha = Clamp01(Scalar(rest, key));
    } else if (key == "tr") {
      current_.alpha = 1.0f - Clamp01(Scalar(rest, key));
    } else if (key == "map_d") {
      tex.alpha = Texture(rest, key).file;
      tex.alpha_from_first_channel = true;
    } else if (key == "ke") {
      Color(rest, key, current_.emission, /*clamp=*/false);
    } else if (key == "map_ke") {
      tex.emission = Texture(rest, key).file;
    } else if (key == "pr") {
      p.roughness = Clamp01(Scalar(rest, key));
      has_pr_ = true;
    } else if (key == "pm") {
      p.metallic = Clamp01(Scalar(rest, key));
    } else if (key == "ps") {
      p.sheen = Clamp01(Scalar(rest, key));
    } else if (key == "pc") {
      p.clearcoat = Clamp01(Scalar(rest, key));
    } else if (key == "pcr") {
      p.clearcoat_gloss = 1.0f - Clamp01(Scalar(rest, key));
    } else if (key == "aniso") {
      p.anisotropic = Clamp01(Scalar(rest, key));
    } else if (key == "map_kd") {
      tex.base_color = Texture(rest, key).file;
    } else if (key == "map_pr") {
      tex.roughness = Texture(rest, key).file;
    } else if (key == "map_pm") {
      tex.metallic = Texture(rest, key).file;
    } else if (key == "norm" || key == "map_kn") {
      tex.normal = Texture(rest, key).file;
    } else if (key == "map_bump" || key == "bump") {
      bump_ = Texture(rest, key);
    } else if (key == "disp") {
      disp_ = Texture(rest, key);
    }
  }

  void Finish() {
    if (!in_material_) return;
    if (!has_pr_ && has_ns_) {
      // Blinn-Phong exponent to microfacet width (Walter et al. 2007, Eq. 33 inverted):
      // alpha = sqrt(2 / (Ns + 2)); Disney's roughness is sqrt(alpha).
      const float alpha = std::sqrt(2.0f / (ns_ + 2.0f));
      current_.params.roughness = Clamp01(std::sqrt(alpha));
    }
    // Coverage: a map_d is a cut-out mask (foliage cards), a constant d < 1 a partly transparent
    // surface, drawn stochastically.
    if (!current_.textures.alpha.empty())
      current_.alpha_mode = AlphaMode::kMask;
    else if (current_.alpha < 1)
      current_.alpha_mode = AlphaMode::kBlend;
    // A true displacement map wins over a bump map; both are heights.
    const TextureStatement& height = !disp_.file.empty() ? disp_ : bump_;
    if (!height.file.empty()) {
      current_.textures.displacement = height.file;
      current_.displacement.scale = (height.has_mm ? height.range_gain : 1.0f) *
                                    (height.has_bm ? height.bump_multiplier : 1.0f);
      current_.displacement.bias = height.has_mm ? height.range_base : 0.0f;
    }
    materials_.push_back(std::move(current_));
    in_material_ = false;
  }

  const std::filesystem::path& path_;
  const std::filesystem::path dir_;
  std::size_t line_number_ = 0;
  std::vector<Material> materials_;
  Material current_;
  bool in_material_ = false, has_pr_ = false, has_ns_ = false;
  float ns_ = 0;
  TextureStatement bump_, disp_;
};

}  // namespace

std::vector<Material> ReadMtlFile(const std::filesystem::path& path) {
  return MtlReader(path).Run();
}

}  // namespace svolod::baker::import
