// `uniplane bench ...`: the bench subcommands, registered on the CLI by host/cli/main.cpp. They live here,
// next to the benches they run, so that the CLI depends on the benches and never the other way round.
#pragma once

#include <CLI/CLI.hpp>

#include "host/util/run_options.h"

namespace uniplane::bench {

// Adds `bench` and its subcommands to `app`; `g` (the CLI's global options) is read when a command runs,
// so it must outlive app.parse().
void add_bench_command(CLI::App& app, host::RunOptions& g);

}  // namespace uniplane::bench
