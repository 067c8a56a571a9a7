// The cases of a validation as bytes, and back: what the ranks of `mpirun … quadtune validate` send to
// rank 0; and a process's share of one tune evaluation (EvaluationShare), what the ranks of
// `mpirun … quadtune tune` send each other once per evaluation. Every double travels as its exact 64 bits (NaN payloads, infinities and −0 included), every
// integer at a fixed width, little-endian whatever the host, so the cases rank 0 decodes are the cases
// the ranks flew, to the bit. One Put/Get pair per struct, fields in declaration order: a field added to
// a struct is one line in each.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "optimize/validation.hpp"

namespace quadtune {

/// Bytes of `cases`, in order (a header with the format version and the count, then each case).
[[nodiscard]] std::string EncodeValidationCases(const std::vector<ValidationCase>& cases);
/// The cases of EncodeValidationCases, in order. Throws std::runtime_error for bytes it did not write
/// (another version, a truncated or overlong message).
[[nodiscard]] std::vector<ValidationCase> DecodeValidationCases(std::string_view bytes);

/// Bytes of one process's share of an evaluation (a header, the margin violations, the runs).
[[nodiscard]] std::string EncodeEvaluationShare(const EvaluationShare& share);
/// The share of EncodeEvaluationShare. Throws std::runtime_error for bytes it did not write.
[[nodiscard]] EvaluationShare DecodeEvaluationShare(std::string_view bytes);

}  // namespace quadtune
