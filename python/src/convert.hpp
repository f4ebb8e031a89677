#pragma once
// Shared by the binding files: NumPy conversions that name the argument, and
// the interruptible runner that releases the GIL around solves.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <string>
#include <thread>

namespace marl_ik::bindings {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A 1-D float64 vector from any array-like; other shapes raise ValueError naming `name`.
inline Eigen::VectorXd to_vector(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of numbers");
  if (a.ndim() != 1) {
    throw py::value_error(std::string(name) + " must be 1-D, got an array with " + std::to_string(a.ndim()) +
                          " dimensions");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

/// A row-major (N, k) float64 matrix from any array-like; other shapes raise ValueError
/// naming `name` and what a row is (`rows`).
inline Eigen::MatrixXd to_matrix(const py::handle& obj, const char* name, const char* rows = "one target per row") {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of numbers");
  if (a.ndim() != 2) {
    throw py::value_error(std::string(name) + " must be 2-D with " + rows + ", got " +
                          std::to_string(a.ndim()) + " dimensions");
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

/// Any-dimensional float64 array from any array-like, or ValueError naming `name`.
inline Array to_array(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of numbers");
  return a;
}

/// Runs `solve` on a worker thread while this thread, which holds the GIL,
/// checks for signals every 50 ms. On Ctrl-C the stop flag ends the solve
/// within a few hundred steps, the worker is joined, and KeyboardInterrupt
/// (or whatever the signal handler raised) propagates: no thread is left running.
template <typename Result>
Result run_interruptible(const std::function<Result(const std::atomic<bool>*)>& solve) {
  std::atomic<bool> stop{false};
  std::packaged_task<Result()> task([&] { return solve(&stop); });
  std::future<Result> done = task.get_future();
  std::thread worker(std::move(task));
  while (true) {
    bool ready;
    {
      py::gil_scoped_release release;
      ready = done.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      stop = true;
      {
        py::gil_scoped_release release;
        worker.join();
      }
      throw py::error_already_set();
    }
  }
  worker.join();
  return done.get();  // rethrows the solver's exception (e.g. its input checks), if any
}

void bind_robot(py::module_& m);
void bind_config(py::module_& m);
void bind_solver(py::module_& m);
void bind_io(py::module_& m);
void bind_envs(py::module_& m);
void bind_model_ik(py::module_& m);
void bind_pose(py::module_& m);
void bind_noise(py::module_& m);

}  // namespace marl_ik::bindings
