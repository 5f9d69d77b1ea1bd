#pragma once
/// @file Labelled laser points for training the remission classifier, as a plain CSV file:
/// a header line naming the columns (any order; `range`, `incidence`, `remission` and `label`
/// required; `probability`, `x`, `y`, `z`, `stamp` optional; unknown columns are ignored),
/// then one point per line. label: 1 = vegetation, 0 = street. Units: m, rad, raw remission,
/// s. Lines starting with '#' are comments. readCsvByName is the column-by-name reader every
/// CSV file of the core goes through (training sets, BorealTC runs).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vegetation_nav {

struct TrainingSample {
  float range = 0.0f;                  ///< [m]
  float incidence = 0.0f;              ///< [rad]
  float remission = 0.0f;              ///< raw scanner remission
  int label = 0;                       ///< 1 = vegetation, 0 = street
  float probability = 1.0f;            ///< labeller's confidence in `label` (1 when unknown)
  float x = 0.0f, y = 0.0f, z = 0.0f;  ///< [m] fixed frame (0 when unknown)
  double stamp = 0.0;                  ///< [s] (0 when unknown)
};

/// Reads a training-set CSV. Fails (false, *err names file, line and column) on a missing
/// required column, a duplicate column, a short line, a non-numeric or non-finite value or a
/// label other than 0/1. Points are appended to *samples only on success.
bool readTrainingSetCsv(const std::string& path, std::vector<TrainingSample>* samples,
                        std::string* err);

/// One column a CSV reader wants, found by its header name.
struct CsvColumn {
  std::string name;
  bool required = true;
  double fallback = 0.0;  ///< the value of an optional column the file lacks
};

/// Receives one data row: values[k] belongs to columns[k] (or is its fallback). Returns false
/// with *why to stop reading (the error becomes "file:line: why").
using CsvRowCallback =
    std::function<bool(const double* values, std::size_t line, std::string* why)>;

/// The one way the core reads CSV files: the first line that is neither blank nor a `#`
/// comment is a header naming the columns, and columns are taken by that name, in any order.
/// Unknown and unnamed columns are ignored (their cells are not parsed). Errors name the file
/// and, where one line is at fault, "file:line": a missing required column (named), a wanted
/// column named twice, a row whose cell count differs from the header's, a wanted cell that is
/// not a finite number. present (may be null) tells which columns the header has.
bool readCsvByName(const std::string& path, const std::vector<CsvColumn>& columns,
                   const CsvRowCallback& row, std::string* err,
                   std::vector<bool>* present = nullptr);

/// Writes all columns atomically (tmp file + fsync + rename), round-trip exact for floats.
bool writeTrainingSetCsv(const std::string& path, const std::vector<TrainingSample>& samples,
                         std::string* err);

}  // namespace vegetation_nav
