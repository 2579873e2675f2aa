// What OpenMesh's PLY and OFF readers do not do: validate the header before they read (it crashes
// on a header that declares no element and loops forever on one without end_header); read the
// `tristrips` element of the classic scan archives, whose `vertex_indices` lists are strips with
// -1 restarting a strip (OpenMesh still reads the vertices; this walks the elements only to find
// the strips); and read the common binary layout at the speed of the disk, where OpenMesh's
// reader takes one value at a time from an istream.
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "import_internal.h"

namespace svolod::baker::import {
namespace {

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

// The scalar types of the PLY header, by their size in bytes (0: unknown).
int ScalarSize(std::string_view type) {
  static constexpr std::pair<std::string_view, int> kTypes[] = {
      {"char", 1},   {"int8", 1},    {"uchar", 1},  {"uint8", 1},  {"short", 2}, {"int16", 2},
      {"ushort", 2}, {"uint16", 2},  {"int", 4},    {"int32", 4},  {"uint", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : kTypes)
    if (name == type) return size;
  return 0;
}

bool IsFloatType(std::string_view type) {
  return type.starts_with("float") || type == "double";
}
bool IsSignedType(std::string_view type) {
  return type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" ||
         type == "int32";
}

struct PlyProperty {
  std::string name, type;  // type: the item type for a list
  std::string count_type;  // non-empty for a list
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  // bytes from the file's start to the first element's data
};

// Reads and validates the header: a format line, elements with known property types, and
// end_header, within a bounded number of lines.
PlyHeader ReadPlyHeader(const std::filesystem::path& path, std::istream& in) {
  std::string line;
  if (!std::getline(in, line) || Trim(line) != "ply") Fail(path, "not a PLY file (no 'ply' line)");
  PlyHeader header;
  bool format = false;
  // A header is a few dozen lines; a long run without end_header is not a PLY header.
  for (int lines = 0; lines < 100000 && std::getline(in, line); ++lines) {
    // Printable text, one field per token: OpenMesh splits on any whitespace (a form feed
    // inside a name made a second element for it, and its sniffing looped).
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    // Comments may be in any encoding (UTF-8 from a scanner's software); no line may hold a
    // control character.
    const bool comment = line.starts_with("comment") || line.starts_with("obj_info");
    if (std::any_of(line.begin(), line.end(), [&](char c) {
          const auto u = static_cast<unsigned char>(c);
          return (u < 0x20 && c != '\t') || u == 0x7f || (u > 0x7f && !comment);
        }))
      Fail(path, "PLY header line " + std::to_string(lines + 2) + " holds a control character");
    std::string_view rest = line;
    const std::string_view keyword = NextToken(rest);
    const auto nothing_more = [&] {
      if (!NextToken(rest).empty())
        Fail(path, "PLY header line '" + std::string(Trim(line)) + "' holds more than it should");
    };
    if (keyword == "end_header") {
      if (!format) Fail(path, "PLY header without a format line");
      if (header.elements.empty()) Fail(path, "PLY header declares no element");
      header.data_offset = static_cast<std::size_t>(in.tellg());
      return header;
    }
    if (keyword == "format") {
      const std::string_view name = NextToken(rest);
      if (name == "ascii")
        header.encoding = PlyEncoding::kAscii;
      else if (name == "binary_little_endian")
        header.encoding = PlyEncoding::kBinaryLittleEndian;
      else if (name == "binary_big_endian")
        header.encoding = PlyEncoding::kBinaryBigEndian;
      else
        Fail(path, "unknown PLY format '" + std::string(name) + "'");
      // Every PLY is version 1.0; OpenMesh's header sniffing looped on a garbled one.
      if (NextToken(rest) != "1.0") Fail(path, "PLY format version is not 1.0");
      format = true;
    } else if (keyword == "element") {
      PlyElement e;
      e.name = NextToken(rest);
      if (e.name.empty() || !ParseNumber(NextToken(rest), e.count))
        Fail(path, "PLY element line '" + std::string(Trim(line)) + "' needs a name and a count");
      nothing_more();
      header.elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (header.elements.empty())
        Fail(path, "PLY property '" + std::string(Trim(line)) + "' before any element");
      PlyProperty p;
      std::string_view type = NextToken(rest);
      if (type == "list") {
        p.count_type = NextToken(rest);
        type = NextToken(rest);
        if (ScalarSize(p.count_type) == 0 || IsFloatType(p.count_type))
          Fail(path,
               "PLY list property '" + std::string(Trim(line)) + "' has no integer count type");
      }
      p.type = type;
      p.name = NextToken(rest);
      if (ScalarSize(p.type) == 0 || p.name.empty())
        Fail(path, "PLY property '" + std::string(Trim(line)) + "' has an unknown type");
      nothing_more();
      header.elements.back().properties.push_back(std::move(p));
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      Fail(path, "unknown PLY header keyword '" + std::string(keyword) + "'");
    }
  }
  Fail(path, "PLY header without end_header");
}

// One scalar of a binary record as the header types it.
struct BinaryScalar {
  int size = 0;
  bool is_float = false, is_signed = false, little_endian = true;  // the file's byte order

  BinaryScalar(std::string_view type, PlyEncoding encoding)
      : size(ScalarSize(type)),
        is_float(IsFloatType(type)),
        is_signed(IsSignedType(type)),
        little_endian(encoding != PlyEncoding::kBinaryBigEndian) {}

  // The value's bits, assembled by shifts: right on a host of either byte order.
  std::uint64_t Bits(const unsigned char* p) const {
    std::uint64_t bits = 0;
    for (int k = 0; k < size; ++k)
      bits |= std::uint64_t{p[little_endian ? k : size - 1 - k]} << (8 * k);
    return bits;
  }
  double Real(const unsigned char* p) const {
    const std::uint64_t bits = Bits(p);
    return size == 4 ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)))
                     : std::bit_cast<double>(bits);
  }
  std::int64_t Integer(const unsigned char* p) const {
    const std::uint64_t bits = Bits(p);
    if (is_signed && size < 8 && (bits >> (8 * size - 1)) != 0)
      return static_cast<std::int64_t>(bits) - (std::int64_t{1} << (8 * size));
    return static_cast<std::int64_t>(bits);
  }
};

// Reads element data one scalar at a time, in either encoding; every read is bounds-checked.
class PlyScalarReader {
 public:
  PlyScalarReader(const std::filesystem::path& path, PlyEncoding encoding, std::string data)
      : path_(path), encoding_(encoding), data_(std::move(data)) {}

  // The next scalar of `type` as a double (exact for every integer type).
  double Next(std::string_view type) {
    if (encoding_ == PlyEncoding::kAscii) return NextAscii();
    const BinaryScalar scalar(type, encoding_);
    const auto size = static_cast<std::size_t>(scalar.size);
    if (data_.size() - position_ < size) Fail(path_, "PLY data ends early");
    const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + position_);
    position_ += size;
    return scalar.is_float ? scalar.Real(p) : static_cast<double>(scalar.Integer(p));
  }

  std::string context;  // "vertex 7: ", the record being read, for messages

  // How many values property `p` holds in this record: 1 for a scalar, else the list's count,
  // which must be a whole number no larger than the data left (each item takes at least a
  // byte), so that no count drives a loop past the file.
  std::uint64_t ItemCount(const PlyProperty& p) {
    if (p.count_type.empty()) return 1;
    const double n = Next(p.count_type);
    if (!(n >= 0) || n != std::floor(n) || n > static_cast<double>(data_.size() - position_))
      Fail(path_, context + "a list of " + std::to_string(n) + " items, more than the file holds");
    return static_cast<std::uint64_t>(n);
  }

  // Skips `count` records of fixed `stride` bytes (binary only).
  void Skip(std::uint64_t count, std::size_t stride) {
    if (stride != 0 && count > (data_.size() - position_) / stride)
      Fail(path_, "PLY data ends early");
    position_ += static_cast<std::size_t>(count) * stride;
  }

 private:
  double NextAscii() {
    // from_chars reads "inf" and "nan"; the caller judges finiteness.
    while (position_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[position_])))
      ++position_;
    const std::size_t start = position_;
    while (position_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[position_])))
      ++position_;
    double value = 0;
    if (start == position_) Fail(path_, context + "PLY data ends early");
    if (!ParseNumber(std::string_view(data_).substr(start, position_ - start), value))
      Fail(path_, context + "PLY data holds '" +
                      data_.substr(start, std::min<std::size_t>(position_ - start, 32)) +
                      "', not a number");
    return value;
  }

  const std::filesystem::path& path_;
  PlyEncoding encoding_;
  std::string data_;
  std::size_t position_ = 0;
};

// A binary body read in chunks: Take(n) gives n contiguous bytes, refilling as it goes, so that
// no copy of the whole file is held beside the mesh. It knows the bytes the body has left, so
// that no count read from the file can make it allocate more than that.
class ChunkedInput {
 public:
  ChunkedInput(std::ifstream& in, std::uint64_t body_bytes)
      : in_(in), unread_(body_bytes), buffer_(kChunk) {}

  // The bytes not yet taken.
  std::uint64_t left() const { return unread_ + (end_ - position_); }

  // The next n bytes, or nullptr when the file holds fewer.
  const unsigned char* Take(std::size_t n) {
    if (n > left()) return nullptr;
    if (end_ - position_ < n) Refill(n);
    if (end_ - position_ < n) return nullptr;
    const unsigned char* p = buffer_.data() + position_;
    position_ += n;
    return p;
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;

  void Refill(std::size_t n) {
    if (position_ > 0 && end_ > position_)
      std::memmove(buffer_.data(), buffer_.data() + position_, end_ - position_);
    end_ -= position_;
    position_ = 0;
    if (buffer_.size() < n) buffer_.resize(n);  // at most left(): Take checked
    const auto want =
        static_cast<std::streamsize>(std::min<std::uint64_t>(buffer_.size() - end_, unread_));
    in_.read(reinterpret_cast<char*>(buffer_.data() + end_), want);
    const auto got = static_cast<std::size_t>(in_.gcount());
    end_ += got;
    unread_ -= std::min<std::uint64_t>(got, unread_);
    if (got < static_cast<std::size_t>(want)) unread_ = 0;  // the file is shorter than it was
  }

  std::ifstream& in_;
  std::uint64_t unread_;
  std::vector<unsigned char> buffer_;
  std::size_t position_ = 0, end_ = 0;
};

// Appends the triangles of one strip: consecutive triples with alternating winding, so that all
// face the way the first does; triangles with a repeated vertex (strips join through them) are
// skipped.
void AppendStrip(const std::vector<std::uint32_t>& strip,
                 std::vector<std::array<std::uint32_t, 3>>& triangles) {
  for (std::size_t i = 0; i + 2 < strip.size(); ++i) {
    std::array<std::uint32_t, 3> t = {strip[i], strip[i + 1], strip[i + 2]};
    if (i % 2 == 1) std::swap(t[0], t[1]);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    triangles.push_back(t);
  }
}

}  // namespace

DeclaredCounts CheckPlyHeader(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  const PlyHeader header = ReadPlyHeader(path, in);
  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(path, error);
  const std::uint64_t data = size > header.data_offset ? size - header.data_offset : 0;
  DeclaredCounts declared;
  for (const PlyElement& e : header.elements) {
    // The fewest bytes a record can take: each scalar, or each list's count; in ASCII a digit
    // and a separator per value.
    std::uint64_t least = 0;
    for (const PlyProperty& p : e.properties)
      least += header.encoding == PlyEncoding::kAscii
                   ? 2
                   : static_cast<std::uint64_t>(
                         ScalarSize(p.count_type.empty() ? p.type : p.count_type));
    if (least > 0 && e.count > data / least)
      Fail(path, "the header declares " + std::to_string(e.count) + " " + e.name +
                     " records, more than the file's " + std::to_string(data) +
                     " bytes of data can hold");
    if (e.name == "vertex") declared.vertices = e.count;
    if (e.name == "face") declared.faces = e.count;
  }
  // An ASCII body is walked before OpenMesh reads it: its reader grows without bound on a
  // value it cannot parse ("inf", "x"). Every value must be a finite number and every list
  // count a sane one, and the records must all be there.
  if (header.encoding == PlyEncoding::kAscii) {
    in.seekg(static_cast<std::streamoff>(header.data_offset));
    PlyScalarReader reader(path, header.encoding,
                           std::string(std::istreambuf_iterator<char>(in), {}));
    for (const PlyElement& e : header.elements)
      for (std::uint64_t r = 0; r < e.count; ++r)
        for (const PlyProperty& p : e.properties) {
          reader.context = e.name + " " + std::to_string(r) + ": ";
          const std::uint64_t n = reader.ItemCount(p);
          for (std::uint64_t k = 0; k < n; ++k)
            if (!std::isfinite(reader.Next(p.type)))
              Fail(path,
                   e.name + " " + std::to_string(r) + ": " + p.name + " is not a finite number");
        }
  }
  return declared;
}

std::optional<DeclaredCounts> CheckOffHeader(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(path, error);
  // The keyword line ([ST][C][N][4][n]OFF, or with BINARY) alone, then the counts nv nf ne on
  // a line of their own, as OpenMesh reads them (it took the counts from the next line whatever
  // else the keyword line held).
  std::string line;
  const auto next_line_tokens = [&]() {
    std::vector<std::string> tokens;
    for (int lines = 0; tokens.empty() && lines < 1000 && std::getline(in, line); ++lines) {
      std::string_view rest = std::string_view(line).substr(0, line.find('#'));
      for (std::string_view t = NextToken(rest); !t.empty(); t = NextToken(rest))
        tokens.emplace_back(t);
    }
    return tokens;
  };
  const std::vector<std::string> keyword = next_line_tokens();
  if (keyword.empty() || !keyword[0].ends_with("OFF"))
    Fail(path, "not an OFF file (no OFF keyword)");
  if (keyword.size() == 2 && keyword[1] == "BINARY") return std::nullopt;  // counts are binary
  if (keyword.size() > 1) Fail(path, "the OFF keyword line holds more than the keyword");
  const std::vector<std::string> tokens = next_line_tokens();
  DeclaredCounts declared;
  std::int64_t counts[3] = {0, 0, 0};
  if (tokens.size() < 2 || tokens.size() > 3)
    Fail(path, "the OFF header needs three counts >= 0 (vertices, faces, edges)");
  for (std::size_t k = 0; k < tokens.size(); ++k)
    if (!ParseNumber(tokens[k], counts[k]) || counts[k] < 0)
      Fail(path, "the OFF header needs three counts >= 0 (vertices, faces, edges)");
  // A vertex takes at least three values, a face a count and three indices: two bytes each.
  declared.vertices = static_cast<std::uint64_t>(counts[0]);
  declared.faces = static_cast<std::uint64_t>(counts[1]);
  if (declared.vertices > size / 6 || declared.faces > size / 8)
    Fail(path, "the header declares " + std::to_string(counts[0]) + " vertices and " +
                   std::to_string(counts[1]) + " faces, more than its " + std::to_string(size) +
                   " bytes can hold");
  // An ASCII body holds a line per vertex and per face: OpenMesh reads a file cut short without
  // a word (repeating its last face).
  // A face line starts with its vertex count, which OpenMesh reads unsigned (-4 asked for 4
  // GB): at least 3, and no more than the values on the line.
  std::uint64_t records = 0;
  while (std::getline(in, line)) {
    std::string_view rest = std::string_view(line).substr(0, line.find('#'));
    const std::string_view first = NextToken(rest);
    if (first.empty()) continue;
    if (records++ < declared.vertices || records > declared.vertices + declared.faces) continue;
    std::int64_t n = 0;
    std::size_t values = 0;
    for (std::string_view t = NextToken(rest); !t.empty(); t = NextToken(rest)) ++values;
    if (!ParseNumber(first, n) || n < 3 || static_cast<std::uint64_t>(n) > values)
      Fail(path, "face " + std::to_string(records - declared.vertices - 1) + " declares " +
                     std::string(first) + " vertices, and its line holds " +
                     std::to_string(values) + " values");
  }
  if (records < declared.vertices + declared.faces)
    Fail(path, "the header declares " + std::to_string(counts[0]) + " vertices and " +
                   std::to_string(counts[1]) + " faces; the file holds " + std::to_string(records) +
                   " records (cut short)");
  return declared;
}

bool ReadBinaryPly(const std::filesystem::path& path, const PlyRecords& records) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  const PlyHeader header = ReadPlyHeader(path, in);
  if (header.encoding == PlyEncoding::kAscii || header.elements.size() != 2 ||
      header.elements[0].name != "vertex" || header.elements[1].name != "face")
    return false;
  const PlyElement& vertices = header.elements[0];
  const PlyElement& faces = header.elements[1];
  // The vertex record: a fixed stride, x y z at their offsets; texture coordinates are
  // OpenMesh's to read (their names vary).
  std::size_t stride = 0, offset[3] = {0, 0, 0};
  std::optional<BinaryScalar> axis[3];
  for (const PlyProperty& p : vertices.properties) {
    if (!p.count_type.empty()) return false;
    for (const char* uv : {"u", "v", "s", "t", "texture_u", "texture_v", "texture_s", "texture_t"})
      if (p.name == uv) return false;
    for (int a = 0; a < 3; ++a)
      if (p.name == std::string(1, static_cast<char>('x' + a))) {
        if (!IsFloatType(p.type) || axis[a]) return false;
        axis[a].emplace(p.type, header.encoding);
        offset[a] = stride;
      }
    stride += static_cast<std::size_t>(ScalarSize(p.type));
  }
  if (!axis[0] || !axis[1] || !axis[2]) return false;
  if (faces.properties.size() != 1) return false;
  const PlyProperty& list = faces.properties[0];
  if (list.count_type.empty() || IsFloatType(list.type) ||
      (list.name != "vertex_indices" && list.name != "vertex_index"))
    return false;
  const BinaryScalar count(list.count_type, header.encoding);
  const BinaryScalar index(list.type, header.encoding);

  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(path, error);
  in.seekg(static_cast<std::streamoff>(header.data_offset));
  ChunkedInput input(in, size > header.data_offset ? size - header.data_offset : 0);
  if (records.reserve) records.reserve(vertices.count, faces.count);
  for (std::uint64_t v = 0; v < vertices.count; ++v) {
    const unsigned char* r = input.Take(stride);
    if (!r) return true;
    const float p[3] = {static_cast<float>(axis[0]->Real(r + offset[0])),
                        static_cast<float>(axis[1]->Real(r + offset[1])),
                        static_cast<float>(axis[2]->Real(r + offset[2]))};
    records.vertex(p);
  }
  std::vector<std::int64_t> corners;
  for (std::uint64_t f = 0; f < faces.count; ++f) {
    const unsigned char* c = input.Take(static_cast<std::size_t>(count.size));
    if (!c) return true;
    const std::int64_t n = count.Integer(c);
    if (n < 0)
      Fail(path, "face " + std::to_string(f) + ": a list of " + std::to_string(n) + " items");
    // A list longer than the body's rest ends the records (cut short), before any allocation.
    if (static_cast<std::uint64_t>(n) > input.left() / static_cast<unsigned>(index.size))
      return true;
    const unsigned char* items =
        input.Take(static_cast<std::size_t>(n) * static_cast<std::size_t>(index.size));
    if (!items) return true;
    corners.resize(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < corners.size(); ++k)
      corners[k] = index.Integer(items + k * static_cast<std::size_t>(index.size));
    records.face(corners);
  }
  return true;
}

std::vector<std::array<std::uint32_t, 3>> ReadPlyTristrips(const std::filesystem::path& path,
                                                           std::size_t vertex_count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  const PlyHeader header = ReadPlyHeader(path, in);
  const auto strips = std::find_if(header.elements.begin(), header.elements.end(),
                                   [](const PlyElement& e) { return e.name == "tristrips"; });
  if (strips == header.elements.end()) return {};

  in.seekg(static_cast<std::streamoff>(header.data_offset));
  PlyScalarReader reader(path, header.encoding,
                         std::string(std::istreambuf_iterator<char>(in), {}));
  // Walk the elements before the strips, record by record (a fixed stride skips binary ones).
  for (auto e = header.elements.begin(); e != strips; ++e) {
    const bool fixed = std::none_of(e->properties.begin(), e->properties.end(),
                                    [](const PlyProperty& p) { return !p.count_type.empty(); });
    if (fixed && header.encoding != PlyEncoding::kAscii) {
      std::size_t stride = 0;
      for (const PlyProperty& p : e->properties)
        stride += static_cast<std::size_t>(ScalarSize(p.type));
      reader.Skip(e->count, stride);
      continue;
    }
    for (std::uint64_t r = 0; r < e->count; ++r)
      for (const PlyProperty& p : e->properties) {
        const std::uint64_t n = reader.ItemCount(p);
        for (std::uint64_t k = 0; k < n; ++k) reader.Next(p.type);
      }
  }

  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> strip;
  for (std::uint64_t r = 0; r < strips->count; ++r)
    for (const PlyProperty& p : strips->properties) {
      const std::uint64_t n = reader.ItemCount(p);
      const bool indices = p.name == "vertex_indices" && !p.count_type.empty();
      strip.clear();
      for (std::uint64_t k = 0; k < n; ++k) {
        const double v = reader.Next(p.type);
        if (!indices) continue;
        if (v == -1) {
          AppendStrip(strip, triangles);
          strip.clear();
        } else if (v >= 0 && v < static_cast<double>(vertex_count) && v == std::floor(v)) {
          strip.push_back(static_cast<std::uint32_t>(v));
        } else {
          Fail(path, "tristrips vertex index " + std::to_string(static_cast<long long>(v)) +
                         " is out of range (" + std::to_string(vertex_count) + " vertices)");
        }
      }
      AppendStrip(strip, triangles);
    }
  return triangles;
}

DeclaredCounts CheckStl(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  DeclaredCounts declared;
  declared.vertices_known = false;
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() >= 84 && bytes.size() == 84 + 50 * std::uint64_t{count}) {  // binary
    for (std::uint32_t f = 0; f < count; ++f)
      for (int k = 3; k < 12; ++k) {  // the three vertices (the normal is recomputed)
        float v = 0;
        std::memcpy(&v, bytes.data() + 84 + 50 * std::size_t{f} + 4 * k, 4);
        if (!std::isfinite(v) || std::abs(v) > 1e15f)
          Fail(path, "facet " + std::to_string(f) + " has a vertex value " + std::to_string(v) +
                         ", not a finite number within 1e15");
      }
    declared.faces = count;
    return declared;
  }
  std::string_view rest = bytes;
  std::size_t line_number = 0;
  while (!rest.empty()) {
    const auto end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    ++line_number;
    const std::string_view keyword = NextToken(line);
    if (keyword == "facet") ++declared.faces;
    if (keyword != "vertex") continue;
    for (int k = 0; k < 3; ++k) {
      const std::string_view token = NextToken(line);
      double v = 0;
      if (!ParseNumber(token, v) || !std::isfinite(v) || std::abs(v) > 1e15)
        Fail(path, "line " + std::to_string(line_number) + ": vertex value '" + std::string(token) +
                       "' is not a finite number within 1e15");
    }
  }
  return declared;
}

}  // namespace svolod::baker::import
