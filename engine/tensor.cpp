#include "engine/tensor.h"

#include "engine/vk/context.h"

namespace uniplane {

Tensor Tensor::empty(vk::Context& ctx, Shape shape, DType dtype, std::string name) {
  for (int64_t d : shape)
    if (d < 0) throw Error("tensor '" + name + "': negative dimension in shape " + shape_string(shape));
  Tensor t;
  t.ctx_ = &ctx;
  t.shape_ = std::move(shape);
  t.dtype_ = dtype;
  t.name_ = name.empty() ? "tensor" : std::move(name);
  // Zero-element tensors still own a small buffer, so binding them is valid.
  const VkDeviceSize bytes = std::max<VkDeviceSize>(t.bytes(), 16);
  // Round up to 16 bytes: vec4 texel views may then read the last partial texel.
  t.buffer_ = std::make_shared<vk::Buffer>(ctx, (bytes + 15) / 16 * 16, t.name_);
  return t;
}

int64_t Tensor::dim(int i) const {
  const int r = rank();
  const int k = i < 0 ? i + r : i;
  if (k < 0 || k >= r)
    throw Error("tensor '" + name_ + "' of shape " + shape_string(shape_) + " has no dimension " +
                std::to_string(i));
  return shape_[size_t(k)];
}

Tensor Tensor::slice(int64_t begin, int64_t end) const {
  if (rank() == 0 || begin < 0 || end < begin || end > shape_[0])
    throw Error("tensor '" + name_ + "' of shape " + shape_string(shape_) + ": bad slice [" +
                std::to_string(begin) + ", " + std::to_string(end) + ")");
  Tensor t = *this;
  const int64_t row = shape_numel(Shape(shape_.begin() + 1, shape_.end()));
  t.offset_ = offset_ + VkDeviceSize(begin * row) * dtype_size(dtype_);
  t.shape_[0] = end - begin;
  return t;
}

Tensor Tensor::reshape(Shape shape) const {
  if (shape_numel(shape) != numel())
    throw Error("tensor '" + name_ + "': cannot reshape " + shape_string(shape_) + " to " +
                shape_string(shape));
  Tensor t = *this;
  t.shape_ = std::move(shape);
  return t;
}

vk::Arg Tensor::arg(VkFormat texel_format) const {
  if (!buffer_) throw Error("binding an undefined tensor");
  // Bind at least 16 bytes (the buffer is padded), so empty and tiny tensors stay valid descriptors.
  const VkDeviceSize avail = buffer_->size() - offset_;
  const VkDeviceSize size =
      std::min<VkDeviceSize>(avail, std::max<VkDeviceSize>((bytes() + 15) / 16 * 16, 16));
  return vk::Arg{buffer_, offset_, size, texel_format};
}

void Tensor::check_host_type(DType host, size_t count, const char* what) const {
  if (!buffer_) throw Error(std::string(what) + " of an undefined tensor");
  if (host != dtype_)
    throw Error(std::string(what) + " of tensor '" + name_ + "': host data is " + dtype_name(host) +
                ", the tensor is " + dtype_name(dtype_));
  if (count != size_t(numel()))
    throw Error(std::string(what) + " of tensor '" + name_ + "' (" + shape_string(shape_) +
                "): " + std::to_string(count) + " host elements for " + std::to_string(numel()));
}

}  // namespace uniplane
