// The cross-entropy method's fit of importance sampling's proposal (docs/ESTIMATE.md): the elite
// episodes clustered by k-means, a Gaussian fitted to each group.
#include <algorithm>
#include <cmath>

#include "ast/estimation.h"

namespace mldm::ast::estimation {

// k-means of the elite episodes' per-step mean disturbances into at most k groups,
// seeded by farthest points from the best episode (deterministic).
std::vector<int> ClusterElite(const std::vector<const Episode*>& elite, int k) {
  const std::size_t n = elite.size();
  std::vector<int> label(n, 0);
  if (n == 0 || k <= 1) return label;
  const std::size_t dims = elite[0]->sum.size();
  auto feature = [&](std::size_t e, std::size_t i) { return elite[e]->sum[i] / static_cast<double>(elite[e]->steps); };
  std::vector<std::vector<double>> centers;
  centers.push_back(std::vector<double>(dims));
  for (std::size_t i = 0; i < dims; ++i) centers[0][i] = feature(0, i);
  auto dist2 = [&](std::size_t e, const std::vector<double>& c) {
    double d = 0.0;
    for (std::size_t i = 0; i < dims; ++i) d += (feature(e, i) - c[i]) * (feature(e, i) - c[i]);
    return d;
  };
  while (static_cast<int>(centers.size()) < k) {
    std::size_t far = 0;
    double best = -1.0;
    for (std::size_t e = 0; e < n; ++e) {
      double d = kInf;
      for (const auto& c : centers) d = std::min(d, dist2(e, c));
      if (d > best) {
        best = d;
        far = e;
      }
    }
    if (best <= 0.0) break;
    std::vector<double> c(dims);
    for (std::size_t i = 0; i < dims; ++i) c[i] = feature(far, i);
    centers.push_back(std::move(c));
  }
  for (int iter = 0; iter < 50; ++iter) {
    bool changed = false;
    for (std::size_t e = 0; e < n; ++e) {
      int best = 0;
      double bd = kInf;
      for (std::size_t j = 0; j < centers.size(); ++j)
        if (const double d = dist2(e, centers[j]); d < bd) {
          bd = d;
          best = static_cast<int>(j);
        }
      if (label[e] != best) changed = true;
      label[e] = best;
    }
    for (std::size_t j = 0; j < centers.size(); ++j) {
      std::vector<double> c(dims, 0.0);
      int count = 0;
      for (std::size_t e = 0; e < n; ++e)
        if (label[e] == static_cast<int>(j)) {
          ++count;
          for (std::size_t i = 0; i < dims; ++i) c[i] += feature(e, i);
        }
      if (count > 0) {
        for (double& v : c) v /= count;
        centers[j] = std::move(c);
      }
    }
    if (!changed && iter > 0) break;
  }
  return label;
}

// The cross-entropy fit: each component of the new proposal is the likelihood-ratio weighted
// Gaussian of the values its elite episodes drew.
Mixture FitMixture(const std::vector<const Episode*>& elite, const std::vector<int>& label, int groups,
                   const std::vector<ast::Disturbance>& nominal, double min_stddev) {
  Mixture m;
  const std::size_t dims = nominal.size();
  double max_log_w = -kInf;
  for (const Episode* e : elite) max_log_w = std::max(max_log_w, e->log_w);
  for (int j = 0; j < groups; ++j) {
    double w_sum = 0.0, n_sum = 0.0;
    std::vector<double> s(dims, 0.0), s2(dims, 0.0);
    for (std::size_t e = 0; e < elite.size(); ++e) {
      if (label[e] != j) continue;
      const double w = std::exp(elite[e]->log_w - max_log_w);
      w_sum += w;
      n_sum += w * static_cast<double>(elite[e]->steps);
      for (std::size_t i = 0; i < dims; ++i) {
        s[i] += w * elite[e]->sum[i];
        s2[i] += w * elite[e]->sum_sq[i];
      }
    }
    if (!(w_sum > 0.0) || !(n_sum > 0.0)) continue;
    ast::Proposal q;
    for (std::size_t i = 0; i < dims; ++i) {
      const double mean = s[i] / n_sum;
      const double var = std::max(0.0, s2[i] / n_sum - mean * mean);
      q.mean.push_back(mean);
      q.stddev.push_back(std::max(min_stddev * nominal[i].stddev, std::sqrt(var)));
    }
    m.component.emplace_back(std::move(q));
  }
  // Equal shares: a component whose elite are fewer (one side of a symmetric failure, say) is
  // not starved in the next generation and lost; the likelihood ratio corrects the shares.
  m.weight.assign(m.component.size(), 1.0 / static_cast<double>(std::max<std::size_t>(1, m.component.size())));
  return m;
}

}  // namespace mldm::ast::estimation
