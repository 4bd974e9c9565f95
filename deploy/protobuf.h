// The few protocol-buffer wire-format encodings an ONNX file needs (varint, length-
// delimited, fixed32), written directly: an ONNX model is a handful of nested messages,
// and generating code from onnx.proto would add protoc and libprotobuf to the build for it.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace gear::deploy {

class ProtoWriter {
 public:
  // wire type 0: int32, int64 and enum fields
  void varint(int field, std::int64_t v) {
    key(field, 0);
    raw_varint(static_cast<std::uint64_t>(v));
  }
  // wire type 2: string and bytes fields
  void bytes(int field, std::string_view s) {
    key(field, 2);
    raw_varint(s.size());
    buf_.append(s.data(), s.size());
  }
  // wire type 2: an embedded message
  void message(int field, const ProtoWriter& m) { bytes(field, m.buf_); }
  // wire type 5: a float field
  void f32(int field, float v) {
    key(field, 5);
    char b[4];
    std::memcpy(b, &v, 4);  // protobuf fixed32 is little-endian, as x86 and ARM are
    buf_.append(b, 4);
  }
  // repeated int64 in packed form
  void packed(int field, const std::vector<std::int64_t>& v) {
    ProtoWriter p;
    for (auto x : v) p.raw_varint(static_cast<std::uint64_t>(x));
    bytes(field, p.buf_);
  }
  const std::string& str() const { return buf_; }

 private:
  void key(int field, int wire) { raw_varint(static_cast<std::uint64_t>(field) << 3 | wire); }
  void raw_varint(std::uint64_t v) {
    while (v >= 0x80) {
      buf_.push_back(static_cast<char>(v | 0x80));
      v >>= 7;
    }
    buf_.push_back(static_cast<char>(v));
  }
  std::string buf_;
};

}  // namespace gear::deploy
