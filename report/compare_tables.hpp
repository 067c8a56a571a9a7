// The tables of `quadtune compare`, in the paper's layout: one row per metric and axis, for each
// controller (DCLIPID, cascade PID, conventional PID) the simulated figure beside the paper's reported
// one (docs/experiments.md §4.3), and the controller that did best in the simulation. Printed as text, written
// as CSV and JSON.
#pragma once

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "study/experiments.hpp"
#include "io/json_writer.hpp"

namespace quadtune {

struct TableCell {
  double value = NAN;    ///< NaN: no figure
  double high = NAN;     ///< upper end of a range (value = lower end)
  std::string text{};    ///< shown instead of the figure when set, e.g. "diverged at t = 52.3 s"
  bool flagged = false;  ///< breaks a limit (margins), marked "!"
};

struct TableColumn {
  std::string key{};     ///< CSV/JSON key, e.g. "dclipid_sim", "cascade_paper"
  std::string header{};  ///< e.g. "DCLIPID sim"
};

struct TableRow {
  std::string metric{};  ///< key, e.g. "rise_time_s"
  std::string label{};   ///< e.g. "rise time 10-90 %"
  std::string axis{};    ///< "x", "y", "z", "roll", …, or ""
  std::string unit{};
  int decimals = 2;
  std::vector<TableCell> cells{};  ///< one per column
  std::string best{};              ///< the family that did best in the primary result set, "tie: a, b", or ""
};

struct Table {
  std::string id{};     ///< file stem, e.g. "fig8_step"
  std::string title{};  ///< e.g. "Fig. 8a-c: 1 m step on x, y and z at once (10 s, no wind, the airframe as it is)"
  std::vector<TableColumn> columns{};
  std::vector<TableRow> rows{};
  std::vector<std::string> notes{};
};

/// A named set of results, e.g. "sim" (the bundled gains), or "tuned" and "bundled".
struct ResultSet {
  std::string name{};
  const std::vector<ControllerResults>* results = nullptr;
};

/// The experiment tables (Fig. 8 step and sine, Table 4, Fig. 11) and the loop-margin table. The first
/// set is the primary one (its winner fills `best`); further sets are shown beside it; the paper's
/// numbers follow each family's columns.
std::vector<Table> BuildTables(const std::vector<ResultSet>& sets, const WindCalibration& calibration,
                               const MarginLimits& limits);

/// How a cell prints ("-" for no figure, "diverged at t = …", "0.05-0.21", "38.1 !").
std::string CellText(const TableCell& cell, int decimals);

void PrintTable(std::ostream& out, const Table& table);
void WriteTableCsv(std::ostream& out, const Table& table);
/// {"id", "title", "columns": [...], "rows": [{"metric", "axis", "unit", <column key>: number | string |
/// null, ..., "best"}], "notes": [...]}
void WriteTableJson(JsonWriter& json, const Table& table);

/// "DCLIPID", "cascade PID", "PID".
std::string FamilyTitle(const std::string& family);

}  // namespace quadtune
