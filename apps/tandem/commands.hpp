#pragma once
#include <string>
#include <vector>

namespace tandem::cli {

using Args = std::vector<std::string>;

int model_command(const Args& args);
int eval_command(const Args& args);
int demo_command(const Args& args);
int solve_command(const Args& args);
int bench_command(const Args& args);
/// tandem bench goals (bench_goals.cpp): args after "goals".
int bench_goals(const Args& args);
int soak_command(const Args& args);

/// Prints a model (joints, limits, masses, frames) and, for a robot YAML, what the YAML adds.
void print_model_file(const std::string& file);

}  // namespace tandem::cli
