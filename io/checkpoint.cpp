#include "io/checkpoint.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "io/input_error.hpp"
#include "io/number_text.hpp"
#include "io/sha256.hpp"

namespace quadtune {
namespace {

std::string NumberText(double value) { return ShortestText(value); }  // "inf", "-inf", "nan" included

std::optional<double> ParseStored(const std::string& text) {
  if (text == "inf") return INFINITY;
  if (text == "-inf") return -INFINITY;
  if (text == "nan") return NAN;
  return ParseNumber(text);
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
    cells.push_back(line.substr(start, comma - start));
  }
  cells.push_back(line.substr(start));
  return cells;
}

std::string Header(const std::vector<std::string>& names) {
  std::string header;
  for (const std::string& name : names) header += name + ",";
  return header + "cost,g";
}

}  // namespace

std::string CheckpointFirstLine(const std::string& fingerprint) {
  return "# quadtune tune checkpoint v1 fingerprint=" + fingerprint;
}

Checkpoint::Checkpoint(std::filesystem::path path, Mode mode, const std::string& fingerprint,
                       const std::vector<std::string>& names, bool writes)
    : path_(std::move(path)), writes_(writes) {
  const std::string first = CheckpointFirstLine(fingerprint), header = Header(names);
  if (mode == Mode::kResume) {
    std::error_code ec;
    if (std::filesystem::is_directory(path_, ec)) {
      throw MakeInputError(path_, 0, "", "the checkpoint of a stopped run (to --resume it)", "a directory");
    }
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw MakeInputError(path_, 0, "", "the checkpoint of a stopped run (to --resume it)", "no such file");
    std::string line;
    std::getline(in, line);
    if (line.ends_with('\r')) {  // an editor or a transfer changed the line ends: not another problem's
      throw MakeInputError(path_, 1, "", "a checkpoint with the LF line ends tune writes",
                           "CRLF line ends (convert it back, e.g. with dos2unix)");
    }
    if (!line.starts_with("# quadtune tune checkpoint v1 fingerprint=")) {
      throw MakeInputError(path_, 1, "", "a quadtune tune checkpoint", Quoted(line, 60));
    }
    if (line != first) {
      throw MakeInputError(path_, 1, "fingerprint",
                           "the checkpoint of this problem with these airframe and gains files (and this quadtune version)",
                           "one of other inputs (start afresh with --force instead of --resume)");
    }
    std::getline(in, line);
    if (line != header) {  // name the first column that differs: the headers are long
      const std::vector<std::string> want = SplitCommas(header), got = SplitCommas(line);
      std::size_t i = 0;
      while (i < want.size() && i < got.size() && want[i] == got[i]) ++i;
      const std::string expected = i < want.size() ? Quoted(want[i]) : std::string("no more columns");
      const std::string found = i < got.size() ? Quoted(got[i]) : std::string("no more columns");
      throw MakeInputError(path_, 2, "column " + std::to_string(i + 1),
                           expected + " (the columns tune writes for this problem)", found);
    }
    std::streamoff complete = in.tellg();  // end of the last complete row
    const std::size_t n = names.size();
    std::string rows;
    for (int number = 3; std::getline(in, line); ++number) {
      if (in.eof()) break;  // no newline after it: a row cut short by a kill
      const std::vector<std::string> cells = SplitCommas(line);
      if (cells.size() < n + 1) {
        throw MakeInputError(path_, number, "", "at least " + std::to_string(n + 1) + " numbers (x, cost, g…)",
                             std::to_string(cells.size()) + " cells");
      }
      std::vector<double> x(n);
      StoredEvaluation stored;
      int column = 1;  // 1-based character column of the cell's start
      for (std::size_t i = 0; i < cells.size(); column += static_cast<int>(cells[i].size()) + 1, ++i) {
        const std::optional<double> v = ParseStored(cells[i]);
        if (!v) throw MakeCellError(path_, number, column, "", "a number in every cell", Quoted(cells[i]));
        // Only what an evaluation writes, since the search takes a row as it is: a finite point, a finite
        // cost (the objective's is finite for every point, a crash's included: cost/objective.hpp) and
        // constraint values that are finite or -inf (a limit that is off).
        const std::string found = Quoted(cells[i]);
        if (i < n) {
          if (!std::isfinite(*v)) {
            throw MakeCellError(path_, number, column, names[i], "a finite parameter value", found);
          }
          x[i] = *v;
        } else if (i == n) {
          if (!std::isfinite(*v)) {
            throw MakeCellError(path_, number, column, "cost", "a finite cost (every evaluation has one)", found);
          }
          stored.cost = *v;
        } else {
          if (!(*v < INFINITY)) {
            throw MakeCellError(path_, number, column, "g", "a finite constraint value or -inf (a limit that is off)",
                                found);
          }
          stored.constraints.push_back(*v);
        }
      }
      stored_[x] = stored;
      ++resumed_;
      rows += line + "\n";
      complete = in.tellg();
    }
    in.close();
    resumed_sha256_ = Sha256Hex(rows);
    if (!writes_) return;
    std::filesystem::resize_file(path_, static_cast<std::uintmax_t>(complete), ec);
    if (ec) throw MakeInputError(path_, 0, "", "a checkpoint we can write to", ec.message());
    out_.open(path_, std::ios::binary | std::ios::app);
  } else {
    if (!writes_) return;
    out_.open(path_, std::ios::binary | std::ios::trunc);
    out_ << first << "\n" << header << "\n";
    out_.flush();
  }
  if (!out_) throw MakeInputError(path_, 0, "", "a checkpoint file we can write", std::strerror(errno));
}

std::optional<StoredEvaluation> Checkpoint::Find(const Eigen::VectorXd& x) const {
  const std::vector<double> key(x.data(), x.data() + x.size());
  const auto it = stored_.find(key);
  if (it == stored_.end()) return std::nullopt;
  return it->second;
}

void Checkpoint::Record(const Eigen::VectorXd& x, const StoredEvaluation& result) {
  if (writes_) {
    std::string row;
    for (Eigen::Index i = 0; i < x.size(); ++i) row += NumberText(x[i]) + ",";
    row += NumberText(result.cost);
    for (const double g : result.constraints) row += "," + NumberText(g);
    out_ << row << "\n";
    out_.flush();
    if (!out_) throw MakeInputError(path_, 0, "", "a complete write of the checkpoint", "a write error (disk full?)");
  }
  stored_[std::vector<double>(x.data(), x.data() + x.size())] = result;
}

}  // namespace quadtune
