#pragma once
/// @file Platt scaling: a sigmoid from SVM decision values to class probabilities.
#include <string>
#include <vector>

namespace vegetation_nav {

/// Fits Platt's sigmoid P(y=1|f) = 1 / (1 + exp(A f + B)) by the robust Newton method of
/// Lin, Lin & Weng (2007), with Platt's smoothed targets. y: 1 = positive, 0 = negative.
/// fix_b_zero fits A only. Deterministic. Returns false when the input is unusable.
bool fitPlatt(const std::vector<double>& f, const std::vector<int>& y, bool fix_b_zero, double* a,
              double* b, std::string* err);

/// P(y = 1 | f) = 1 / (1 + exp(a f + b)), without overflow for any finite a f + b.
double plattProbability(double a, double b, double f);

}  // namespace vegetation_nav
