#include "app/rank_status.hpp"

#include <stdexcept>

#include "io/input_error.hpp"

namespace quadtune::app {
namespace {

// The first byte of a status: what follows it.
constexpr char kResultFollows = 'R', kUsageErrorFollows = 'U', kInputErrorFollows = 'I', kErrorFollows = 'E';

}  // namespace

std::string RankResult(const std::string& bytes) { return kResultFollows + bytes; }

std::string RankFailure(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const UsageError& e) {
    return kUsageErrorFollows + std::string(e.what());
  } catch (const InputError& e) {
    return kInputErrorFollows + std::string(e.what());
  } catch (const std::exception& e) {
    return kErrorFollows + std::string(e.what());
  } catch (...) {
    return kErrorFollows + std::string("an exception that is not a std::exception");
  }
}

std::vector<std::string> ResultsOrFirstFailure(const std::vector<std::string>& statuses) {
  std::vector<std::string> results;
  for (const std::string& s : statuses) {
    if (s.empty()) throw std::runtime_error("a rank of the MPI job sent nothing");
    const std::string body = s.substr(1);
    if (s.front() == kUsageErrorFollows) throw UsageError(body);
    if (s.front() == kInputErrorFollows) throw InputError(body);
    if (s.front() != kResultFollows) throw std::runtime_error(body);
    results.push_back(body);
  }
  return results;
}

}  // namespace quadtune::app
