#pragma once
// Internals shared by the descriptor sources (not installed API): the little-endian blob format
// of view features, visual vocabularies and view histograms. A blob starts with a 4-byte magic
// and a u32 version; every number after it is a little-endian u32 (floats as their IEEE bits).
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "unfold/common/error.hpp"

namespace unfold::descriptor::detail {

/// Appends v to s as 4 little-endian bytes.
inline void put_u32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

/// The little-endian u32 at bytes [at, at + 4) of s; the caller has checked that they exist.
inline std::uint32_t get_u32(std::string_view s, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + k])) << (8 * k);
  return v;
}

/// Appends the IEEE-754 bits of f to s as a little-endian u32 (bit-exact: NaN payloads, -0).
inline void put_f32(std::string& s, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(s, bits);
}

/// The float whose IEEE-754 bits are the little-endian u32 at bytes [at, at + 4) of s.
inline float get_f32(std::string_view s, std::size_t at) {
  const std::uint32_t bits = get_u32(s, at);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

/// The start of a blob: the 4 magic bytes, then the version.
inline std::string blob_header(const char (&magic)[4], std::uint32_t version) {
  std::string s(magic, 4);
  put_u32(s, version);
  return s;
}

/// Checks the start of a blob of the given kind ("vocabulary" in the messages): throws
/// Error(context, "not a KIND blob") when it is shorter than min_size (at least 8) or does not
/// start with magic, and Error(context, "unsupported version N") when its version is not version.
inline void check_blob_header(std::string_view bytes, std::size_t min_size, const char (&magic)[4],
                              std::uint32_t version, const std::string& context, const std::string& kind) {
  if (bytes.size() < min_size || std::memcmp(bytes.data(), magic, 4) != 0)
    throw Error(context, "not a " + kind + " blob");
  const std::uint32_t found = get_u32(bytes, 4);
  if (found != version) throw Error(context, "unsupported version " + std::to_string(found));
}

/// Throws Error(context, "size S does not match COUNT UNIT") when the blob's size is not expected,
/// the size its header implies for count items ("rows", "words", "entries").
inline void check_blob_size(std::string_view bytes, std::uint64_t expected, std::uint64_t count,
                            const std::string& unit, const std::string& context) {
  if (bytes.size() != expected)
    throw Error(context, "size " + std::to_string(bytes.size()) + " does not match " + std::to_string(count) + " " +
                             unit);
}

}  // namespace unfold::descriptor::detail
