#include "host/backbone/planarrecon_import.h"

#include <string>
#include <vector>

#include "engine/nn/safetensors.h"
#include "engine/nn/safetensors_values.h"
#include "engine/util/error.h"

namespace uniplane::backbone {

void import_planarrecon_weights(const std::string& path, MnasFpn& net) {
  const nn::SafeTensorsFile file = nn::load_safetensors(path);
  const std::string prefix = file.find("backbone2d.conv0.0.weight") ? "backbone2d." : "";
  auto get = [&](const std::string& name, const Shape& shape) {
    const nn::SafeTensor* t = file.find(prefix + name);
    if (!t) throw Error(path + ": tensor '" + prefix + name + "' is missing (PlanarRecon backbone weights)");
    if (t->shape != shape)
      throw Error(path + ": tensor '" + prefix + name + "' is " + shape_string(t->shape) + ", expected " +
                  shape_string(shape));
    return nn::read_f32(*t, path);  // F32, or F16 / BF16 / F64 converted
  };
  struct Upload {
    Tensor target;
    std::vector<float> values;
  };
  std::vector<Upload> uploads;
  for (const ConvLayerInfo& l : net.conv_layers()) {
    const ConvUnit& u = *l.unit;
    const int64_t cout = u.cout(), k = u.params().kernel, cin_g = u.cin() / u.params().groups;
    const std::vector<float> oihw = get(l.name + ".weight", {cout, cin_g, k, k});
    std::vector<float> weight(oihw.size());
    for (int64_t o = 0; o < cout; ++o)
      for (int64_t i = 0; i < cin_g; ++i)
        for (int64_t y = 0; y < k; ++y)
          for (int64_t x = 0; x < k; ++x)
            weight[size_t(((o * k + y) * k + x) * cin_g + i)] =
                oihw[size_t(((o * cin_g + i) * k + y) * k + x)];
    uploads.push_back({u.weight().value, std::move(weight)});
    if (!l.conv_bn) {
      if (u.bias()) uploads.push_back({u.bias()->value, get(l.name + ".bias", {cout})});
      continue;
    }
    const nn::BatchNorm& bn = l.conv_bn->bn();
    const std::string& bn_name = l.bn_name;
    std::vector<float> var = get(bn_name + ".running_var", {cout});
    for (size_t c = 0; c < var.size(); ++c)
      if (!(var[c] >= 0))
        throw Error(path + ": tensor '" + prefix + bn_name + ".running_var' has a negative or NaN value at " +
                    std::to_string(c));
    uploads.push_back({bn.weight().value, get(bn_name + ".weight", {cout})});
    uploads.push_back({bn.bias().value, get(bn_name + ".bias", {cout})});
    uploads.push_back({bn.running_mean().value, get(bn_name + ".running_mean", {cout})});
    uploads.push_back({bn.running_var().value, std::move(var)});
    float count = 0;
    if (const nn::SafeTensor* t = file.find(prefix + bn_name + ".num_batches_tracked")) {
      if (shape_numel(t->shape) != 1)
        throw Error(path + ": tensor '" + t->name + "' must hold one value, got " +
                    nn::safetensors_dtype_name(t->dtype) + " " + shape_string(t->shape));
      // torch saves it as I64: any integer or float dtype, converted exactly.
      count = nn::read_f32(*t, path, nn::IntegerToF32::exact)[0];
    }
    uploads.push_back({bn.num_batches_tracked().value, {count}});
  }
  for (Upload& up : uploads) up.target.upload(up.values);
  net.arena().touch();
}

}  // namespace uniplane::backbone
