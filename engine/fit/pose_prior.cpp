#include "engine/fit/pose_prior.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {

Status PosePriorLearnOptions::validate() const {
  if (!(limit_quantile >= 0 && limit_quantile < 0.5))
    return Error("pose prior: limit_quantile must be in [0, 0.5)");
  if (!(limit_margin >= 0 && limit_margin < 3.2))
    return Error("pose prior: limit_margin must be 0 to pi radians");
  if (!(variance_floor > 0)) return Error("pose prior: variance_floor must be positive");
  return Status::Ok();
}

std::vector<JointPriorTerm> PosePrior::terms(double weight, double limit_weight,
                                             const std::vector<int>& joints) const {
  std::vector<JointPriorTerm> out(mean.size());
  for (int j : joints) {
    if (j <= 0 || j >= numJoints()) continue;
    out[j].mean = mean[j];
    out[j].precision = weight * covariance[j].inverse();
    out[j].lower = lower[j];
    out[j].upper = upper[j];
    out[j].limit_weight = limit_weight;
  }
  return out;
}

double PosePrior::mahalanobis(int joint, const Eigen::Vector3d& theta) const {
  const Eigen::Vector3d e = theta - mean[joint];
  return std::sqrt(std::max(0.0, e.dot(covariance[joint].ldlt().solve(e))));
}

std::vector<JointPriorTerm> isotropicPriorTerms(int num_joints, const std::vector<double>& weight) {
  std::vector<JointPriorTerm> out(num_joints);
  for (int j = 1; j < num_joints && j < static_cast<int>(weight.size()); ++j)
    out[j].precision = weight[j] * Eigen::Matrix3d::Identity();
  return out;
}

Expected<PosePrior> learnPosePrior(const std::vector<std::vector<double>>& poses,
                                   const PosePriorLearnOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  if (poses.size() < 10)
    return Error("pose prior: at least 10 poses are needed, got " + std::to_string(poses.size()));
  const std::size_t dims = poses[0].size();
  if (dims == 0 || dims % 3 != 0) return Error("pose prior: a pose must hold 3 values per joint");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].size() != dims)
      return Error("pose prior: pose " + std::to_string(i) + " has " +
                   std::to_string(poses[i].size()) + " values, expected " + std::to_string(dims));
    for (double v : poses[i]) {
      if (!std::isfinite(v))
        return Error("pose prior: pose " + std::to_string(i) + " is not finite");
    }
  }
  const int J = static_cast<int>(dims / 3);
  const double n = static_cast<double>(poses.size());
  PosePrior prior;
  prior.samples = static_cast<int>(poses.size());
  std::vector<double> column(poses.size());
  for (int j = 0; j < J; ++j) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& p : poses) m += Eigen::Vector3d(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    m /= n;
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& p : poses) {
      const Eigen::Vector3d e = Eigen::Vector3d(p[3 * j], p[3 * j + 1], p[3 * j + 2]) - m;
      c += e * e.transpose();
    }
    c /= n;
    c.diagonal().array() += options.variance_floor;
    Eigen::Vector3d lo, hi;
    for (int k = 0; k < 3; ++k) {
      for (std::size_t i = 0; i < poses.size(); ++i) column[i] = poses[i][3 * j + k];
      std::sort(column.begin(), column.end());
      const std::size_t a = static_cast<std::size_t>(options.limit_quantile * (column.size() - 1));
      lo[k] = column[a] - options.limit_margin;
      hi[k] = column[column.size() - 1 - a] + options.limit_margin;
    }
    prior.mean.push_back(m);
    prior.covariance.push_back(c);
    prior.lower.push_back(lo);
    prior.upper.push_back(hi);
  }
  return prior;
}

Status savePosePrior(const PosePrior& prior, const std::string& path) {
  nlohmann::json j;
  j["format"] = "mojo-pose-prior";
  j["version"] = 1;
  j["body_model"] = prior.body_model;
  j["source"] = prior.source;
  j["samples"] = prior.samples;
  j["units"] = "axis-angle radians per joint";
  for (int k = 0; k < prior.numJoints(); ++k) {
    nlohmann::json e;
    e["mean"] = {prior.mean[k][0], prior.mean[k][1], prior.mean[k][2]};
    std::vector<double> c(prior.covariance[k].data(), prior.covariance[k].data() + 9);
    e["covariance"] = c;
    e["lower"] = {prior.lower[k][0], prior.lower[k][1], prior.lower[k][2]};
    e["upper"] = {prior.upper[k][0], prior.upper[k][1], prior.upper[k][2]};
    j["joints"].push_back(e);
  }
  return writeFileAtomic(path,
                         j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

Expected<PosePrior> loadPosePrior(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Error(path + ": not valid JSON");
  if (!jsonStringIs(j, "format", "mojo-pose-prior"))
    return Error(path + ": not a MOJO pose prior (field 'format' must be 'mojo-pose-prior')");
  if (!jsonIntegerIs(j, "version", 1))
    return Error(path + ": pose prior version " + jsonValueText(jsonFieldOrNull(j, "version")) +
                 " is not supported (expected 1)");
  if (!j.contains("joints") || !j["joints"].is_array() || j["joints"].empty())
    return Error(path + ": field 'joints' must be a non-empty array");
  PosePrior prior;
  prior.body_model = j.value("body_model", "");
  prior.source = j.value("source", "");
  prior.samples = j.value("samples", 0);
  auto vec = [&](const nlohmann::json& e, const char* key, std::size_t size, std::size_t k,
                 double* out) -> Status {
    if (!e.contains(key) || !e[key].is_array() || e[key].size() != size)
      return Error(path + ": joints[" + std::to_string(k) + "]." + key + " must be " +
                   std::to_string(size) + " numbers");
    for (std::size_t i = 0; i < size; ++i) {
      if (!e[key][i].is_number() || !std::isfinite(e[key][i].get<double>()))
        return Error(path + ": joints[" + std::to_string(k) + "]." + key + " must be numbers");
      out[i] = e[key][i].get<double>();
    }
    return Status::Ok();
  };
  for (std::size_t k = 0; k < j["joints"].size(); ++k) {
    const auto& e = j["joints"][k];
    Eigen::Vector3d m, lo, hi;
    Eigen::Matrix3d c;
    MOJO_RETURN_IF_ERROR(vec(e, "mean", 3, k, m.data()));
    MOJO_RETURN_IF_ERROR(vec(e, "covariance", 9, k, c.data()));
    MOJO_RETURN_IF_ERROR(vec(e, "lower", 3, k, lo.data()));
    MOJO_RETURN_IF_ERROR(vec(e, "upper", 3, k, hi.data()));
    Eigen::LLT<Eigen::Matrix3d> llt(c);
    if (llt.info() != Eigen::Success || (c - c.transpose()).norm() > 1e-9)
      return Error(path + ": joints[" + std::to_string(k) +
                   "].covariance must be symmetric positive definite");
    if ((lo.array() > hi.array()).any())
      return Error(path + ": joints[" + std::to_string(k) + "]: lower limits above upper ones");
    prior.mean.push_back(m);
    prior.covariance.push_back(c);
    prior.lower.push_back(lo);
    prior.upper.push_back(hi);
  }
  return prior;
}

}  // namespace mojo::engine
