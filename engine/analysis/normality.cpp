#include "engine/analysis/normality.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "engine/analysis/stats.h"

namespace edwards::analysis {

int normality_bin_count(std::size_t n) {
  const double nd = static_cast<double>(n);
  const int moore = static_cast<int>(std::ceil(2.0 * std::pow(nd, 0.4)));
  const int cap = static_cast<int>(std::floor(nd / 5.0));
  return std::max(4, std::min(moore, cap));
}

NormalityTest chi_square_normality(std::span<const double> x) {
  if (x.size() < 20) throw std::invalid_argument("normality test needs at least 20 values");
  NormalityTest t;
  const double m = mean(x);
  const double s = standard_deviation(x);
  t.bins = normality_bin_count(x.size());
  t.dof = t.bins - 3;
  const boost::math::normal fitted(m, s > 0.0 ? s : 1.0);
  std::vector<double> inner_edges;
  for (int j = 1; j < t.bins; ++j) {
    inner_edges.push_back(boost::math::quantile(fitted, static_cast<double>(j) / t.bins));
  }
  std::vector<double> counts(static_cast<std::size_t>(t.bins), 0.0);
  for (const double v : x) {
    const auto bin =
        std::upper_bound(inner_edges.begin(), inner_edges.end(), v) - inner_edges.begin();
    counts[static_cast<std::size_t>(bin)] += 1.0;
  }
  const double expected = static_cast<double>(x.size()) / t.bins;
  for (const double c : counts) t.statistic += (c - expected) * (c - expected) / expected;
  const boost::math::chi_squared chi2(t.dof);
  t.p_value = boost::math::cdf(boost::math::complement(chi2, t.statistic));
  t.rejected_at_5pct = t.p_value < 0.05;
  return t;
}

}  // namespace edwards::analysis
