// The one binary STL reader of wbe (the plant's colliders and the contact locator).

#include <bit>
#include <cstring>
#include <fstream>
#include <limits>

#include "wbe/core/mesh.hpp"

namespace wbe::core {

namespace {

constexpr std::int64_t kStlHeader = 80;
constexpr std::int64_t kStlTriangle = 50;  // normal, 3 vertices (12 floats), attribute (2)

float ReadFloat(const unsigned char* p) {
  // STL is little-endian; so is every platform wbe builds on (checked below).
  float value = 0.0F;
  std::memcpy(&value, p, sizeof(value));
  return value;
}

}  // namespace

static_assert(std::endian::native == std::endian::little,
              "ReadBinaryStl reads little-endian floats directly");

StlMesh ReadBinaryStl(const std::filesystem::path& file) {
  const std::string who = file.string() + ": ";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw MeshError(who + "cannot open the STL file");
  }
  std::error_code ec;
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(file, ec));
  if (ec) {
    throw MeshError(who + "cannot read the STL file's size: " + ec.message());
  }
  if (size < kStlHeader + 4) {
    throw MeshError(who + "not a binary STL: " + std::to_string(size) +
                    " bytes, shorter than the 84-byte header");
  }
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    throw MeshError(who + "cannot read " + std::to_string(size) + " bytes");
  }
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + kStlHeader, sizeof(count));
  const std::int64_t expected = kStlHeader + 4 + kStlTriangle * static_cast<std::int64_t>(count);
  if (size != expected) {
    const bool ascii = std::memcmp(bytes.data(), "solid", 5) == 0;
    throw MeshError(who +
                    (ascii ? "an ASCII STL (starts with 'solid' and its size does not fit "
                             "the binary layout); only binary STL is supported: "
                           : "not a valid binary STL: ") +
                    "it declares " + std::to_string(count) + " triangles, which take " +
                    std::to_string(expected) + " bytes, but the file has " + std::to_string(size));
  }
  if (count == 0) {
    throw MeshError(who + "the STL has no triangle");
  }
  StlMesh mesh;
  mesh.triangles = count;
  mesh.vertices.reserve(3 * static_cast<std::size_t>(count));
  mesh.min.setConstant(std::numeric_limits<double>::infinity());
  mesh.max.setConstant(-std::numeric_limits<double>::infinity());
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(count); ++t) {
    const unsigned char* tri = bytes.data() + kStlHeader + 4 + kStlTriangle * t;
    for (int v = 0; v < 3; ++v) {
      const unsigned char* p = tri + 12 + 12 * v;  // after the facet normal
      const Vec3 x(ReadFloat(p), ReadFloat(p + 4), ReadFloat(p + 8));
      if (!x.allFinite()) {
        throw MeshError(who + "triangle " + std::to_string(t) + " (of " + std::to_string(count) +
                        "), vertex " + std::to_string(v) + " is not finite");
      }
      mesh.vertices.push_back(x);
      mesh.min = mesh.min.cwiseMin(x);
      mesh.max = mesh.max.cwiseMax(x);
    }
  }
  return mesh;
}

}  // namespace wbe::core
