// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Pipeline (a frame in; the table, objects, classes, primitives, poses and ranked grasps out) and
// IntentFilter (shared control), on numpy arrays and Clouds.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "bindings.hpp"
#include "results.hpp"
#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/pipeline.hpp"

namespace surfgrasp::python {
namespace {

// A pose given as a 4x4 matrix or as 7 numbers x, y, z, qw, qx, qy, qz (the CLI's --camera-pose).
Eigen::Isometry3d pose_from(py::handle obj, const std::string& name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) PyErr_Clear();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (a && a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(a.data());
    if (!M.allFinite()) raise_value_error(name + ": not finite");
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0 ||
        !M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
      raise_value_error(name + ": the 4x4 matrix is not a rigid transform");
    T.linear() = R;
    T.translation() = M.topRightCorner<3, 1>();
    return T;
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 7)
    raise_value_error(name + ": expected a 4x4 matrix or 7 numbers x, y, z, qw, qx, qy, qz");
  const Eigen::Quaterniond q(a.at(3), a.at(4), a.at(5), a.at(6));
  const double norm = q.norm();
  if (!(norm > 1e-9 && std::isfinite(norm)) || !Eigen::Vector3d(a.at(0), a.at(1), a.at(2)).allFinite())
    raise_value_error(name + ": the quaternion must be finite and non-zero, the position finite");
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(a.at(0), a.at(1), a.at(2));
  return T;
}

// A Pipeline for float32 frames and one for float64 frames, made on first use; one frame at a
// time per Pipeline (process() releases the GIL, so two threads may call the same one).
class PyPipeline {
 public:
  PyPipeline(const std::string& arm, py::handle camera_pose, std::uint64_t seed, bool plan_grasps) {
    if (!arm_by_name(arm.c_str(), arm_)) raise_value_error("arm: unknown arm '" + arm + "' (jaco2 or ur5)");
    if (!camera_pose.is_none()) params_.grasps.camera_pose = pose_from(camera_pose, "camera_pose");
    params_.scene.seed = seed;
    params_.plan_grasps = plan_grasps;
  }

  SceneOut process(py::handle frame, Index width, Index height) {
    py::object source = py::reinterpret_borrow<py::object>(frame);
    if (py::isinstance<io::Cloud>(frame)) {
      const auto& c = frame.cast<const io::Cloud&>();
      if (width == 0 && height == 0 && c.organized()) {
        width = static_cast<Index>(c.width);
        height = static_cast<Index>(c.height);
      }
      source = frame.attr("xyz");
    }
    const Points p = points_from(source, "frame");
    if (width == 0 && height == 0) {
      width = p.width;
      height = p.height;
    }
    if (width < 0 || height < 0 || static_cast<std::int64_t>(width) * height != (width == 0 && height == 0 ? 0 : p.count))
      raise_value_error("frame: width x height (" + std::to_string(width) + " x " + std::to_string(height) +
                        ") does not hold its " + std::to_string(p.count) + " points");
    return dispatch(p, [&](auto tag) { return run(pipeline<decltype(tag)>(), p, width, height); });
  }

  std::string arm() const { return arm_.name; }

 private:
  template <class S>
  Pipeline<S>& pipeline() {
    if constexpr (std::is_same_v<S, float>) {
      if (!f_) f_ = std::make_unique<Pipeline<float>>(arm_, params_);
      return *f_;
    } else {
      if (!d_) d_ = std::make_unique<Pipeline<double>>(arm_, params_);
      return *d_;
    }
  }

  template <class S>
  SceneOut run(Pipeline<S>& pl, const Points& p, Index width, Index height) {
    Status st;
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> one_frame(busy_);
      st = pl.process(p.span<S>(), width, height);
    }
    if (st == Status::invalid_argument && pl.scene().status == Status::invalid_argument)
      raise_value_error("frame: the pipeline's parameters or the frame's shape are invalid");
    return scene_out(pl.scene(), pl.plan(), pl.timing(), p.array, arm_, !params_.grasps.camera_pose.has_value());
  }

  SerialChain arm_;
  PipelineParams params_;
  std::unique_ptr<Pipeline<float>> f_;
  std::unique_ptr<Pipeline<double>> d_;
  std::mutex busy_;
};

IntentFilter make_intent(const py::list& goals) {
  std::vector<Eigen::Isometry3d> g;
  for (const py::handle goal : goals) {
    if (py::isinstance<GraspOut>(goal)) g.push_back(goal.cast<const GraspOut&>().pose());
    else g.push_back(pose_from(goal, "goals[" + std::to_string(g.size()) + "]"));
  }
  if (g.empty()) raise_value_error("goals: at least one goal pose");
  return IntentFilter(std::move(g));
}

}  // namespace

void bind_pipeline(py::module_& m) {
  bind_results(m);
  py::class_<PyPipeline>(m, "Pipeline",
                         "The whole chain, configured once and fed frame after frame: support plane, clusters, "
                         "features, class, fit, grasps, ranking, selection.")
      .def(py::init<const std::string&, py::handle, std::uint64_t, bool>(), py::kw_only(), py::arg("arm") = "jaco2",
           py::arg("camera_pose") = py::none(), py::arg("seed") = 1, py::arg("plan_grasps") = true)
      .def("process", &PyPipeline::process, py::arg("frame"), py::kw_only(), py::arg("width") = 0, py::arg("height") = 0,
           "Run the chain on a Cloud, an (H, W, 3) frame or (N, 3) points (width, height: their grid, if organized).")
      .def_property_readonly("arm", &PyPipeline::arm);

  py::class_<IntentFilter::Estimate>(m, "IntentEstimate")
      .def_readonly("goal", &IntentFilter::Estimate::goal, "the filter's goal (-1: none yet)")
      .def_readonly("confidence", &IntentFilter::Estimate::confidence)
      .def_readonly("nearest", &IntentFilter::Estimate::nearest, "the paper's nearest-goal rule at this pose");
  py::class_<IntentFilter>(m, "IntentFilter", "Which goal (grasp) a teleoperated end effector is heading for.")
      .def(py::init(&make_intent), py::arg("goals"), "goals: Grasps, 4x4 matrices or x, y, z, qw, qx, qy, qz.")
      .def("update", [](IntentFilter& f, py::handle pose) { return f.update(pose_from(pose, "pose")); }, py::arg("pose"))
      .def("reset", &IntentFilter::reset)
      .def_property_readonly("belief", [](const IntentFilter& f) { return std::vector<double>(f.belief()); })
      .def_property_readonly("estimate", &IntentFilter::estimate)
      .def("__len__", &IntentFilter::size);
}

}  // namespace surfgrasp::python
