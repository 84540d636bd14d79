// Dense tensors: a shape, a dtype and a byte range of a device buffer. Row-major and contiguous; views
// are row ranges (slice along the first dimension) and reshapes, sharing the buffer.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/util/error.h"
#include "engine/vk/buffer.h"
#include "engine/vk/recorder.h"
#include "engine/vk/transfer.h"

namespace uniplane {

enum class DType { f32, f16, i32, u32 };
size_t dtype_size(DType t);
const char* dtype_name(DType t);

template <typename T>
constexpr DType dtype_of() {
  if constexpr (std::is_same_v<T, float>)
    return DType::f32;
  else if constexpr (std::is_same_v<T, int32_t>)
    return DType::i32;
  else if constexpr (std::is_same_v<T, uint32_t>)
    return DType::u32;
  else if constexpr (std::is_same_v<T, uint16_t>)
    return DType::f16;  // raw IEEE half bits
  else
    static_assert(sizeof(T) == 0, "unsupported element type");
}

using Shape = std::vector<int64_t>;
std::string shape_string(const Shape& s);  // "3x5x7"
int64_t shape_numel(const Shape& s);

class Tensor {
 public:
  Tensor() = default;
  static Tensor empty(vk::Context& ctx, Shape shape, DType dtype = DType::f32, std::string name = "");
  template <typename T>
  static Tensor from(vk::Context& ctx, Shape shape, std::span<const T> data, std::string name = "") {
    Tensor t = empty(ctx, std::move(shape), dtype_of<T>(), std::move(name));
    t.upload(data);
    return t;
  }
  template <typename T>
  static Tensor from(vk::Context& ctx, Shape shape, const std::vector<T>& data, std::string name = "") {
    return from<T>(ctx, std::move(shape), std::span<const T>(data), std::move(name));
  }

  template <typename T>
  void upload(std::span<const T> data) {
    check_host_type(dtype_of<T>(), data.size(), "upload");
    vk::upload_bytes(*ctx_, *buffer_, offset_, data.data(), data.size() * sizeof(T));
  }
  template <typename T>
  void upload(const std::vector<T>& data) {
    upload(std::span<const T>(data));
  }
  template <typename T>
  std::vector<T> download() const {
    std::vector<T> out(static_cast<size_t>(numel()));
    check_host_type(dtype_of<T>(), out.size(), "download");
    vk::download_bytes(*ctx_, *buffer_, offset_, out.data(), out.size() * sizeof(T));
    return out;
  }

  bool defined() const { return buffer_ != nullptr; }
  const Shape& shape() const { return shape_; }
  int rank() const { return int(shape_.size()); }
  int64_t dim(int i) const;  // negative i counts from the end
  int64_t numel() const { return shape_numel(shape_); }
  DType dtype() const { return dtype_; }
  size_t bytes() const { return size_t(numel()) * dtype_size(dtype_); }
  const std::string& name() const { return name_; }
  vk::Context& context() const { return *ctx_; }
  const std::shared_ptr<vk::Buffer>& buffer() const { return buffer_; }
  VkDeviceSize offset() const { return offset_; }

  // Rows [begin, end) of dimension 0; shares the buffer. Bound views must stay descriptor-aligned,
  // which the recorder checks.
  Tensor slice(int64_t begin, int64_t end) const;
  Tensor reshape(Shape shape) const;

  // The tensor as a bound resource (optionally as a texel buffer of `texel_format`).
  vk::Arg arg(VkFormat texel_format = VK_FORMAT_UNDEFINED) const;
  operator vk::Arg() const { return arg(); }

 private:
  void check_host_type(DType host, size_t count, const char* what) const;

  vk::Context* ctx_ = nullptr;
  std::shared_ptr<vk::Buffer> buffer_;
  VkDeviceSize offset_ = 0;
  Shape shape_;
  DType dtype_ = DType::f32;
  std::string name_;
};

}  // namespace uniplane
