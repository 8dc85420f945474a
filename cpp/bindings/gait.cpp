// Binding of the gait optimization problem: options in, a result out (options.cpp and
// variant.cpp bind the options and the variant).
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/gait_problem.hpp"
#include "hzd/mirror.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

void bindGait(py::module_& m) {
  py::class_<hzd::DomainGuess>(m, "DomainGuess")
      .def(py::init([](Eigen::VectorXd t, Eigen::MatrixXd q, Eigen::MatrixXd v, Eigen::MatrixXd a) {
             return hzd::DomainGuess{std::move(t), std::move(q), std::move(v), std::move(a)};
           }),
           py::arg("t"), py::arg("q"), py::arg("v"), py::arg("a"),
           "t: (K,), q, v, a: (K, nq) node arrays of one domain.");

  py::class_<hzd::DomainTrajectory>(m, "DomainTrajectory")
      .def_readonly("stance", &hzd::DomainTrajectory::stance)
      .def_readonly("t", &hzd::DomainTrajectory::t)
      .def_readonly("q", &hzd::DomainTrajectory::q)
      .def_readonly("v", &hzd::DomainTrajectory::v)
      .def_readonly("a", &hzd::DomainTrajectory::a)
      .def_readonly("u", &hzd::DomainTrajectory::u)
      .def_readonly("wrench", &hzd::DomainTrajectory::wrench)
      .def_readonly("t_mid", &hzd::DomainTrajectory::t_mid)
      .def_readonly("q_mid", &hzd::DomainTrajectory::q_mid)
      .def_readonly("v_mid", &hzd::DomainTrajectory::v_mid)
      .def_readonly("a_mid", &hzd::DomainTrajectory::a_mid)
      .def_readonly("u_mid", &hzd::DomainTrajectory::u_mid)
      .def_readonly("wrench_mid", &hzd::DomainTrajectory::wrench_mid)
      .def_readonly("bezier", &hzd::DomainTrajectory::bezier)
      .def_readonly("output_joints", &hzd::DomainTrajectory::output_joints)
      .def_readonly("phase_type", &hzd::DomainTrajectory::phase_type)
      .def_readonly("phase_min", &hzd::DomainTrajectory::phase_min)
      .def_readonly("phase_max", &hzd::DomainTrajectory::phase_max)
      .def_readonly("v_minus", &hzd::DomainTrajectory::v_minus)
      .def_readonly("v_plus", &hzd::DomainTrajectory::v_plus)
      .def_readonly("impulse", &hzd::DomainTrajectory::impulse);

  py::class_<hzd::GaitResult>(m, "GaitResult")
      .def(py::init<>())
      .def_readonly("success", &hzd::GaitResult::success)
      .def_readonly("status", &hzd::GaitResult::status)
      .def_readonly("iterations", &hzd::GaitResult::iterations)
      .def_readonly("retried", &hzd::GaitResult::retried)
      .def_readonly("solve_time", &hzd::GaitResult::solve_time)
      .def_readonly("eval_time", &hzd::GaitResult::eval_time)
      .def_readonly("build_time", &hzd::GaitResult::build_time,
                    "s, wall: building NLP variants, derivatives and Ipopt instances in this solve")
      .def_readonly("derivatives", &hzd::GaitResult::derivatives)
      .def_readonly("objective", &hzd::GaitResult::objective)
      .def_readonly("max_violation", &hzd::GaitResult::max_violation)
      .def_readonly("worst_constraint", &hzd::GaitResult::worst_constraint)
      .def_property("vx", [](const hzd::GaitResult& r) { return r.command.vx; },
                    [](hzd::GaitResult& r, double v) { r.command.vx = v; })
      .def_property("vy", [](const hzd::GaitResult& r) { return r.command.vy; },
                    [](hzd::GaitResult& r, double v) { r.command.vy = v; })
      .def_readonly("two_domain", &hzd::GaitResult::two_domain)
      .def_readonly("period", &hzd::GaitResult::period)
      .def_readonly("domains", &hzd::GaitResult::domains)
      .def_property(
          "variant", [](const hzd::GaitResult& r) { return r.variant; },
          [](hzd::GaitResult& r, const hzd::Variant& v) { r.variant = v; },
          "the NLP variant of x, lam_g, lam_x (set from a Variant or its text)")
      .def_readonly("start", &hzd::GaitResult::start, "how the solve started")
      .def_readonly("lifted", &hzd::GaitResult::lifted,
                    "a lifted point (two_domain_start), not a solution")
      .def_readwrite("x", &hzd::GaitResult::x)
      .def_readwrite("lam_g", &hzd::GaitResult::lam_g)
      .def_readwrite("lam_x", &hzd::GaitResult::lam_x);

  py::class_<hzd::GaitProblem>(m, "GaitProblem",
                               "HZD gait NLP of a robot; each variant is built once and reused.")
      .def(py::init([](hzd::RobotModel robot, hzd::GaitOptions options,
                       std::optional<hzd::MirrorMap> mirror) {
             return hzd::GaitProblem(std::move(robot), std::move(options),
                                     mirror ? *mirror : hzd::MirrorMap());
           }),
           py::arg("robot"), py::arg("options"), py::arg("mirror") = py::none(),
           "mirror: the robot's left/right map (gaitopt.robot's RobotSpec mirror_perm / "
           "mirror_sign as MirrorMap(perm, sign)); None: derived from the joint names")
      .def(
          "solve",
          [](hzd::GaitProblem& p, double vx, double vy, const std::vector<hzd::DomainGuess>& guess,
             const hzd::GaitResult* warm, const Eigen::VectorXd& standing, bool direct) {
            py::gil_scoped_release release;
            return p.solve(hzd::GaitCommand{vx, vy}, guess, warm, standing, direct);
          },
          py::arg("vx"), py::arg("vy"), py::arg("guess") = std::vector<hzd::DomainGuess>{},
          py::arg("warm") = nullptr, py::arg("standing_q") = Eigen::VectorXd(),
          py::arg("direct") = false,
          "Solve for (vx, vy); see GaitProblem::solve (direct: start the command's own variant "
          "from `guess`, no pre-solve)")
      .def("two_domain_start", &hzd::GaitProblem::twoDomainStart,
           py::arg("one_step"),
           "Primal-dual point of the two-domain variant at (vx, 0) from a converged one-step "
           "result (use as `warm` for a vy != 0 command)")
      .def("variant_for", [](const hzd::GaitProblem& p, double vx, double vy) {
        return p.variantFor(hzd::GaitCommand{vx, vy});
      }, py::arg("vx"), py::arg("vy"), "The NLP variant that solves of (vx, vy) use.")
      .def("size", [](hzd::GaitProblem& p, double vx, double vy) {
        return p.size(hzd::GaitCommand{vx, vy});
      }, py::arg("vx"), py::arg("vy"), "(number of variables, number of constraints)")
      .def("constraint_functions", [](hzd::GaitProblem& p, double vx, double vy, int domain) {
        py::dict out;
        for (const auto& [name, f] : p.constraintFunctions(hzd::GaitCommand{vx, vy}, domain))
          out[py::str(name)] = py::bytes(f.serialize());
        return out;
      }, py::arg("vx"), py::arg("vy"), py::arg("domain"),
         "Serialized casadi.Functions (SX) of the constraint pieces of one domain of the variant "
         "for (vx, vy): node, first, phase, guard, impact, anchor, stance_hold.")
      .def("compile_kernels", [](hzd::GaitProblem& p, double vx, double vy, py::object progress) {
        std::function<void(const std::string&)> cb;
        if (!progress.is_none())
          cb = [progress](const std::string& line) {
            py::gil_scoped_acquire acquire;
            progress(line);
          };
        py::gil_scoped_release release;
        return p.compileKernels(hzd::GaitCommand{vx, vy}, cb);
      }, py::arg("vx"), py::arg("vy"), py::arg("progress") = py::none(),
         "Compile the derivative kernels that solves of (vx, vy) use and the cache lacks "
         "(GaitOptions.derivatives = 'compiled' does it at the first solve); returns the number "
         "of node functions compiled. progress(line) gets a line before the compile and one per "
         "compiled unit.")
      .def("kernel_keys", [](hzd::GaitProblem& p, double vx, double vy) {
        py::gil_scoped_release release;
        return p.kernelKeys(hzd::GaitCommand{vx, vy});
      }, py::arg("vx"), py::arg("vy"),
         "[(key, found)]: the cache keys of the derivative kernels that solves of (vx, vy) use, "
         "each with whether it is in the kernel cache or on the kernel search path (building "
         "the NLP variants, no compile).")
      .def("derivatives", [](hzd::GaitProblem& p, double vx, double vy, const std::vector<double>& x,
                             double lam_f, const std::vector<double>& lam_g) {
        const auto d = p.derivatives(hzd::GaitCommand{vx, vy}, x, lam_f, lam_g);
        auto triplets = [](const casadi::DM& m) {
          std::vector<casadi_int> r, c;
          m.sparsity().get_triplet(r, c);
          return py::make_tuple(r, c, m.nonzeros(), py::make_tuple(m.size1(), m.size2()));
        };
        py::dict out;
        out["g"] = d.g;
        out["jac"] = triplets(d.jac);
        out["hess"] = triplets(d.hess);
        out["derivatives"] = d.derivatives;
        return out;
      }, py::arg("vx"), py::arg("vy"), py::arg("x"), py::arg("lam_f"), py::arg("lam_g"),
         "g, the constraint Jacobian and the upper triangle of the Lagrangian Hessian at a "
         "scaled NLP point, as Ipopt gets them: {'g', 'jac': (rows, cols, values, shape), "
         "'hess': (...), 'derivatives'}.")
      .def_property_readonly("options", &hzd::GaitProblem::options);
}

}  // namespace gaitopt_bindings
