// What each rank of an MPI job did in a step that every rank takes (validate's cases, tune's reading of
// its inputs), as bytes to gather: its result, or the error it met. Every rank takes part in the one
// gather whatever happened to it, so none waits for a rank that failed; the first error in rank order
// is then thrown as the exception one process would have thrown (UsageError, InputError, or else a
// std::runtime_error with the same message), so that it prints once, with the one-process exit code.
#pragma once

#include <exception>
#include <string>
#include <vector>

namespace quadtune::app {

/// A rank's result, to gather.
[[nodiscard]] std::string RankResult(const std::string& bytes);
/// A rank's error, to gather (e.g. std::current_exception() in a catch block).
[[nodiscard]] std::string RankFailure(const std::exception_ptr& error);
/// The results of the gathered statuses, in rank order; throws the first failure in rank order.
[[nodiscard]] std::vector<std::string> ResultsOrFirstFailure(const std::vector<std::string>& statuses);

}  // namespace quadtune::app
