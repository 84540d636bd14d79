#include "host/decoder/plane_decoder_config.h"

#include <cmath>
#include <fstream>

#include "engine/ops/attention.h"
#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/decoder/plane_code.h"
#include "host/volume_net/sparse_unet_config.h"

namespace uniplane::decoder {

namespace {

const char* kFields =
    "hidden, heads, layers, queries, ffn, embedding_channels, key_threshold, key_cap, key_cap_rule, "
    "position_temperature, norm_eps, masked_attention, plane_code";

int64_t integer_field(const nlohmann::json& v, const std::string& source, const std::string& key) {
  if (!v.is_number_integer()) throw Error(source + ": plane decoder \"" + key + "\" must be an integer");
  return v.get<int64_t>();
}

double number_field(const nlohmann::json& v, const std::string& source, const std::string& key) {
  if (!v.is_number()) throw Error(source + ": plane decoder \"" + key + "\" must be a number");
  return v.get<double>();
}

void check_range(int64_t v, int64_t lo, int64_t hi, const std::string& source, const std::string& key) {
  if (v < lo || v > hi)
    throw Error(source + ": plane decoder \"" + key + "\" must be in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "], got " + std::to_string(v));
}

}  // namespace

const char* key_cap_rule_name(KeyCapRule r) {
  return r == KeyCapRule::random ? "random" : "top_occupancy";
}

int64_t PlaneDecoderConfig::input_channels() const {
  return embedding_channels + (plane_code ? kPlaneCodeChannels : 0);
}

PlaneDecoderConfig PlaneDecoderConfig::small() {
  PlaneDecoderConfig c;
  c.embedding_channels = volume_net::SparseUNetConfig{}.embedding_channels;
  return c;
}

PlaneDecoderConfig PlaneDecoderConfig::paper() {
  PlaneDecoderConfig c = small();
  c.hidden = 256;
  c.heads = 8;
  c.layers = 9;
  c.queries = 100;
  c.ffn = 2048;
  c.key_cap = 65536;
  return c;
}

PlaneDecoderConfig PlaneDecoderConfig::preset(const std::string& name) {
  if (name == "small") return small();
  if (name == "paper") return paper();
  throw Error("plane decoder config: unknown preset '" + name + "' (choose small or paper)");
}

PlaneDecoderConfig PlaneDecoderConfig::from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": the plane decoder config must be a JSON object");
  PlaneDecoderConfig c = small();
  for (const auto& [key, value] : j.items()) {
    if (key == "hidden") {
      c.hidden = integer_field(value, source, key);
    } else if (key == "heads") {
      c.heads = integer_field(value, source, key);
    } else if (key == "layers") {
      c.layers = integer_field(value, source, key);
    } else if (key == "queries") {
      c.queries = integer_field(value, source, key);
    } else if (key == "ffn") {
      c.ffn = integer_field(value, source, key);
    } else if (key == "embedding_channels") {
      c.embedding_channels = integer_field(value, source, key);
    } else if (key == "key_threshold") {
      c.key_threshold = number_field(value, source, key);
    } else if (key == "key_cap") {
      c.key_cap = integer_field(value, source, key);
    } else if (key == "key_cap_rule") {
      const std::string rule = value.is_string() ? value.get<std::string>() : "";
      if (rule == "random")
        c.key_cap_rule = KeyCapRule::random;
      else if (rule == "top_occupancy")
        c.key_cap_rule = KeyCapRule::top_occupancy;
      else
        throw Error(source + ": plane decoder \"key_cap_rule\" must be \"random\" or \"top_occupancy\"");
    } else if (key == "position_temperature") {
      c.position_temperature = number_field(value, source, key);
    } else if (key == "norm_eps") {
      c.norm_eps = number_field(value, source, key);
    } else if (key == "masked_attention") {
      if (!value.is_boolean())
        throw Error(source + ": plane decoder \"masked_attention\" must be true or false");
      c.masked_attention = value.get<bool>();
    } else if (key == "plane_code") {
      if (!value.is_boolean()) throw Error(source + ": plane decoder \"plane_code\" must be true or false");
      c.plane_code = value.get<bool>();
    } else {
      throw Error(source + ": unknown plane decoder config field \"" + key + "\" (" + kFields + ")");
    }
  }
  c.validate(source);
  return c;
}

nlohmann::json PlaneDecoderConfig::to_json() const {
  return {{"hidden", hidden},
          {"heads", heads},
          {"layers", layers},
          {"queries", queries},
          {"ffn", ffn},
          {"embedding_channels", embedding_channels},
          {"key_threshold", key_threshold},
          {"key_cap", key_cap},
          {"key_cap_rule", key_cap_rule_name(key_cap_rule)},
          {"position_temperature", position_temperature},
          {"norm_eps", norm_eps},
          {"masked_attention", masked_attention},
          {"plane_code", plane_code}};
}

void PlaneDecoderConfig::validate(const std::string& source) const {
  check_range(hidden, 6, 4096, source, "hidden");  // at least one sin/cos pair per axis
  check_range(heads, 1, hidden, source, "heads");
  if (hidden % heads != 0)
    throw Error(source + ": plane decoder \"heads\" (" + std::to_string(heads) +
                ") must divide \"hidden\" (" + std::to_string(hidden) + ")");
  const int64_t head_dim = hidden / heads;
  if (head_dim % 4 != 0 || head_dim > ops::kAttentionMaxHeadDim)
    throw Error(source + ": plane decoder \"hidden\" / \"heads\" = " + std::to_string(head_dim) +
                " must be a multiple of 4 and at most " + std::to_string(ops::kAttentionMaxHeadDim) +
                " (engine/ops/attention.h)");
  check_range(layers, 1, 64, source, "layers");
  check_range(queries, 1, 4096, source, "queries");
  check_range(ffn, 1, 65536, source, "ffn");
  check_range(embedding_channels, 1, 4096, source, "embedding_channels");
  check_range(key_cap, 1, int64_t(1) << 24, source, "key_cap");
  if (!(std::isfinite(key_threshold) && key_threshold > 0 && key_threshold < 1))
    throw Error(source + ": plane decoder \"key_threshold\" must be in (0, 1)");
  if (!(std::isfinite(position_temperature) && position_temperature > 1))
    throw Error(source + ": plane decoder \"position_temperature\" must be a finite number > 1");
  if (!(std::isfinite(norm_eps) && norm_eps > 0 && norm_eps < 1))
    throw Error(source + ": plane decoder \"norm_eps\" must be in (0, 1)");
}

void PlaneDecoderConfig::check_unet(const volume_net::SparseUNetConfig& unet,
                                    const std::string& source) const {
  if (embedding_channels != unet.embedding_channels)
    throw Error(source + ": plane decoder \"embedding_channels\" " + std::to_string(embedding_channels) +
                " differs from the U-Net's \"embedding_channels\" " +
                std::to_string(unet.embedding_channels) +
                " (the decoder reads the U-Net's embedding_pred output)");
}

PlaneDecoderConfig load_plane_decoder_config(const std::string& name) {
  if (name == "small" || name == "paper") return PlaneDecoderConfig::preset(name);
  limits::check_file_size(name, limits::kMaxJsonFileBytes, "the size of a JSON config");
  std::ifstream in(name);
  if (!in) throw Error("plane decoder config: cannot open '" + name + "' (or use small / paper)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("plane decoder config: " + name + ": " + e.what());
  }
  return PlaneDecoderConfig::from_json(j, name);
}

}  // namespace uniplane::decoder
