#pragma once
// What the harnesses share: FUZZ_PRINT_ERRORS, and for the file readers a scratch folder laid out
// as config/ is (robots/ with the shipped robot YAMLs and URDFs, maps/ with room.bt, empty
// scenarios/ and planner/), so that an input written into it finds the files the shipped
// configurations name relative to themselves.
#include <cstddef>
#include <cstdint>
#include <string>

namespace tandem::fuzz {

/// Writes the input to `relative` (e.g. "scenarios/input.yaml") inside the scratch folder, made
/// on the first call and removed at exit; returns its path.
std::string write_input(const std::string& relative, const std::uint8_t* data, std::size_t size);

/// The refusal an input got: printed with FUZZ_PRINT_ERRORS=1 (to see what a regression input
/// does), else nothing.
void note_refusal(const char* what);

}  // namespace tandem::fuzz
