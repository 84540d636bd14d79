#include "host/volume_net/sparse_unet_config.h"

#include <cmath>
#include <fstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::volume_net {

namespace {

template <typename T>
std::vector<T> number_list(const nlohmann::json& v, const std::string& source, const std::string& key) {
  if (!v.is_array()) throw Error(source + ": \"" + key + "\" must be an array of numbers");
  std::vector<T> out;
  for (const auto& e : v) {
    if (std::is_integral_v<T> ? !e.is_number_integer() : !e.is_number())
      throw Error(source + ": \"" + key + "\" must hold only " +
                  (std::is_integral_v<T> ? "integers" : "numbers"));
    out.push_back(e.get<T>());
  }
  return out;
}

}  // namespace

SparseUNetConfig SparseUNetConfig::tiny() {
  SparseUNetConfig c;
  c.widths = {8, 8, 16, 8, 8};
  c.ratios = {1, 1, 1};
  c.input_channels = {6, 14, 14};
  c.norm_groups = 2;
  c.embedding_channels = 4;
  return c;
}

SparseUNetConfig SparseUNetConfig::preset(const std::string& name) {
  if (name == "paper") return paper();
  if (name == "tiny") return tiny();
  throw Error("sparse U-Net config: unknown preset '" + name + "' (choose paper or tiny)");
}

SparseUNetConfig SparseUNetConfig::from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": the sparse U-Net config must be a JSON object");
  SparseUNetConfig c;
  for (const auto& [key, value] : j.items()) {
    if (key == "widths") {
      const auto w = number_list<int64_t>(value, source, key);
      if (w.size() != 5) throw Error(source + ": \"widths\" must have 5 entries (c0..c4)");
      std::copy(w.begin(), w.end(), c.widths.begin());
    } else if (key == "ratios") {
      c.ratios = number_list<double>(value, source, key);
    } else if (key == "input_channels") {
      c.input_channels = number_list<int64_t>(value, source, key);
    } else if (key == "norm_groups") {
      if (!value.is_number_integer()) throw Error(source + ": \"norm_groups\" must be an integer");
      c.norm_groups = value.get<int>();
    } else if (key == "norm_eps") {
      if (!value.is_number()) throw Error(source + ": \"norm_eps\" must be a number");
      c.norm_eps = value.get<double>();
    } else if (key == "point_branch") {
      if (!value.is_boolean()) throw Error(source + ": \"point_branch\" must be true or false");
      c.point_branch = value.get<bool>();
    } else if (key == "embedding_channels" || key == "head_hidden") {
      if (!value.is_number_integer()) throw Error(source + ": \"" + key + "\" must be an integer");
      (key == "head_hidden" ? c.head_hidden : c.embedding_channels) = value.get<int64_t>();
    } else {
      throw Error(source + ": unknown sparse U-Net config field \"" + key +
                  "\" (widths, ratios, input_channels, norm_groups, norm_eps, point_branch, "
                  "embedding_channels, head_hidden)");
    }
  }
  c.validate(source);
  return c;
}

nlohmann::json SparseUNetConfig::to_json() const {
  return {{"widths", widths},
          {"ratios", ratios},
          {"input_channels", input_channels},
          {"norm_groups", norm_groups},
          {"norm_eps", norm_eps},
          {"point_branch", point_branch},
          {"embedding_channels", embedding_channels},
          {"head_hidden", head_hidden}};
}

void SparseUNetConfig::validate(const std::string& source) const {
  if (ratios.empty() || ratios.size() > 8)
    throw Error(source + ": \"ratios\" must have 1 to 8 entries (one per level)");
  if (input_channels.size() != ratios.size())
    throw Error(source + ": \"input_channels\" must have one entry per level (" +
                std::to_string(ratios.size()) + "), got " + std::to_string(input_channels.size()));
  if (norm_groups < 1 || norm_groups > 1024)
    throw Error(source + ": \"norm_groups\" must be in [1, 1024], got " + std::to_string(norm_groups));
  if (!(std::isfinite(norm_eps) && norm_eps > 0 && norm_eps < 1))
    throw Error(source + ": \"norm_eps\" must be in (0, 1)");
  for (int64_t w : widths)
    if (w < 1 || w > 4096) throw Error(source + ": every entry of \"widths\" must be in [1, 4096]");
  for (size_t l = 0; l < ratios.size(); ++l) {
    if (!(std::isfinite(ratios[l]) && ratios[l] > 0 && ratios[l] <= 16))
      throw Error(source + ": \"ratios\" entries must be in (0, 16] (level " + std::to_string(l) + ")");
    if (input_channels[l] < 1 || input_channels[l] > 4096)
      throw Error(source + ": \"input_channels\" entries must be in [1, 4096] (level " + std::to_string(l) +
                  ")");
    for (int64_t w : level_widths(l))
      if (w < 1 || w % norm_groups != 0)
        throw Error(source + ": level " + std::to_string(l) + " width " + std::to_string(w) +
                    " (widths x ratio) must be a positive multiple of \"norm_groups\" " +
                    std::to_string(norm_groups));
  }
  if (embedding_channels < 1 || embedding_channels > 4096)
    throw Error(source + ": \"embedding_channels\" must be in [1, 4096]");
  if (head_hidden < 0 || head_hidden > 4096) throw Error(source + ": \"head_hidden\" must be in [0, 4096]");
}

std::array<int64_t, 5> SparseUNetConfig::level_widths(size_t level) const {
  std::array<int64_t, 5> w{};
  for (size_t i = 0; i < 5; ++i) w[i] = int64_t(std::lround(double(widths[i]) * ratios.at(level)));
  return w;
}

int64_t SparseUNetConfig::finest_head_hidden() const {
  return head_hidden > 0 ? head_hidden : level_widths(levels() - 1)[4];
}

SparseUNetConfig load_sparse_unet_config(const std::string& name) {
  if (name == "paper" || name == "tiny") return SparseUNetConfig::preset(name);
  limits::check_file_size(name, limits::kMaxJsonFileBytes, "the size of a JSON config");
  std::ifstream in(name);
  if (!in) throw Error("sparse U-Net config: cannot open '" + name + "' (or use paper / tiny)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("sparse U-Net config: " + name + ": " + e.what());
  }
  return SparseUNetConfig::from_json(j, name);
}

}  // namespace uniplane::volume_net
