#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "svolod/baker/build_svo.h"
#include "svolod/format/records.h"

namespace svolod::baker {

namespace {

// The values of format/SPEC.md's BRDF entry, in the entry's order.
constexpr std::size_t kStored = format::kStoredScalars.size();

std::array<float, kStored> Values(const format::DisneyParams& p) {
  std::array<float, kStored> v;
  for (std::size_t k = 0; k < kStored; ++k)
    v[k] = format::Scalar(p, format::kDisneyScalars[format::kStoredScalars[k]]);
  return v;
}

format::DisneyParams FromValues(const std::array<double, kStored>& v) {
  format::DisneyParams p;
  for (std::size_t k = 0; k < kStored; ++k)
    format::Scalar(p, format::kDisneyScalars[format::kStoredScalars[k]]) = static_cast<float>(v[k]);
  return p;
}

std::array<float, kStored> DecodedValues(const EncodedBrdf& set) {
  return Values(format::DecodeBrdf(set.data()));
}

// Whether node i's set is its predecessor's. Neighbouring nodes mostly share a material, so
// most nodes repeat the previous set: they reuse its decoding and its group instead of hashing.
bool RepeatsPrevious(const std::vector<EncodedBrdf>& sets, std::size_t i) {
  return i > 0 && sets[i] == sets[i - 1];
}

// Groups node sets by key_of(set, its decoded values), in order of first occurrence
// (deterministic); each group's entry is the mean of its members.
template <typename KeyOf>
std::vector<std::uint16_t> Group(const std::vector<EncodedBrdf>& sets, KeyOf key_of,
                                 std::vector<format::DisneyParams>* table) {
  std::unordered_map<std::string, std::uint32_t> index;
  std::vector<std::uint32_t> group(sets.size());
  std::vector<std::array<double, kStored>> sums;
  std::vector<double> counts;
  std::array<float, kStored> v{};
  std::uint32_t current = 0;  // set i's group
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (!RepeatsPrevious(sets, i)) {
      v = DecodedValues(sets[i]);
      auto [it, inserted] =
          index.emplace(key_of(sets[i], v), static_cast<std::uint32_t>(sums.size()));
      if (inserted) {
        sums.push_back({});
        counts.push_back(0);
      }
      current = it->second;
    }
    group[i] = current;
    for (std::size_t k = 0; k < kStored; ++k) sums[current][k] += v[k];
    counts[current] += 1;
  }
  table->clear();
  for (std::size_t g = 0; g < sums.size(); ++g) {
    for (double& s : sums[g]) s /= counts[g];
    table->push_back(FromValues(sums[g]));
  }
  return {group.begin(), group.end()};
}

}  // namespace

EncodedBrdf EncodeBrdfSet(const format::DisneyParams& p) {
  EncodedBrdf set;
  format::EncodeBrdf(p, set.data());
  return set;
}

std::vector<std::uint16_t> ClusterBrdfSets(const std::vector<EncodedBrdf>& sets,
                                           std::size_t max_entries,
                                           std::vector<format::DisneyParams>* table,
                                           BrdfClusterReport* report) {
  // First the file's own precision: sets that encode to the same 15 bytes are one entry.
  auto encoded = [](const EncodedBrdf& set, const std::array<float, kStored>&) {
    return std::string(reinterpret_cast<const char*>(set.data()), set.size());
  };
  std::vector<format::DisneyParams> candidate;
  *report = {};
  auto grouped = Group(sets, encoded, &candidate);
  report->distinct_sets = candidate.size();
  report->bits = 0;
  // Then coarser and coarser grids until the table fits the 16-bit index.
  for (int bits = 8; candidate.size() > max_entries && bits >= 1; --bits) {
    const float steps = static_cast<float>((1 << bits) - 1);
    grouped = Group(
        sets,
        [steps](const EncodedBrdf&, const std::array<float, kStored>& values) {
          std::string key;
          for (float v : values)
            key.push_back(static_cast<char>(std::lround(std::clamp(v, 0.0f, 1.0f) * steps)));
          return key;
        },
        &candidate);
    report->bits = bits;
  }
  *table = std::move(candidate);
  report->entries = table->size();
  double sum_sq = 0;
  std::array<double, kStored> e{};
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (!RepeatsPrevious(sets, i)) {  // then its group is the predecessor's too
      const auto a = DecodedValues(sets[i]), b = Values((*table)[grouped[i]]);
      for (std::size_t k = 0; k < kStored; ++k) e[k] = std::abs(double{a[k]} - b[k]);
    }
    for (std::size_t k = 0; k < kStored; ++k) {
      sum_sq += e[k] * e[k];
      report->max_error = std::max(report->max_error, e[k]);
    }
  }
  if (!sets.empty()) report->rms_error = std::sqrt(sum_sq / (kStored * double(sets.size())));
  return grouped;
}

}  // namespace svolod::baker
