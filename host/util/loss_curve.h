// Loss curves of a training run: a CSV (step, each loss, learning rate, step time) and a PNG plot
// (losses on a log scale, the learning rate on a linear right axis), both written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uniplane::host {

struct LossCurve {
  std::vector<std::string> loss_names;      // one column (and one line in the plot) each
  std::vector<int64_t> step;                // per row
  std::vector<std::vector<double>> losses;  // per row, loss_names.size() values
  std::vector<double> lr, step_ms;          // per row

  void add(int64_t s, std::vector<double> l, double learning_rate, double ms);
};

void write_loss_curve_csv(const std::string& path, const LossCurve& curve);
// Reads what write_loss_curve_csv wrote (Error naming the file on a bad header or row).
LossCurve read_loss_curve_csv(const std::string& path);
// Losses on a log scale; the learning-rate axis is left out when every lr is 0 (e.g. validation metrics).
void write_loss_curve_png(const std::string& path, const LossCurve& curve, const std::string& title);

}  // namespace uniplane::host
