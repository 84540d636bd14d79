// The fully connected layer, f32, PyTorch's layout: x is rows x in, the weight is out x in, the bias
// out values, and y = act(x W^T + bias) is rows x out (one GEMM with the fused bias+activation
// epilogue). Its backward is a column-sum shader (shaders/linear/bias_act_backward: dz and the bias
// gradient) followed by two GEMMs (dW = dz^T x, dx = dz W). nn/functional_linear.h records it on a tape.
#pragma once

#include "engine/ops/activation.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

void linear_forward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& bias,
                    Activation act,
                    const Tensor& y);  // bias may be undefined

struct LinearGrads {
  GradOut dx, dweight, dbias;
};

// y is the forward's output (act' is evaluated from it), dy the gradient arriving at y. dz is scratch of
// y's shape (unused, and may be undefined, when act is none and there is no bias gradient to take).
void linear_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, Activation act,
                     const Tensor& y, const Tensor& dy, const Tensor& dz, const LinearGrads& grads);

// The epilogue's backward alone: dz = dy * act'(y), dbias (+)= column sums of dz (if defined).
void bias_act_backward(vk::Recorder& rec, Activation act, const Tensor& y, const Tensor& dy, const Tensor& dz,
                       const GradOut& dbias);

}  // namespace uniplane::ops
