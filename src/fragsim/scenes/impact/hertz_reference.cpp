#include "fragsim/scenes/impact/hertz_reference.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace fragsim::scenes {

namespace {
struct OdeData {
  double k_over_m;
};

// y = (x, v): x' = v, v' = -(k/M) max(x,0)^{3/2}.
int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  const auto* d = static_cast<const OdeData*>(user);
  const double x = NV_Ith_S(y, 0);
  NV_Ith_S(ydot, 0) = NV_Ith_S(y, 1);
  NV_Ith_S(ydot, 1) = x > 0.0 ? -d->k_over_m * x * std::sqrt(x) : 0.0;
  return 0;
}

// Root: the approach returns to zero (rebound). Sign change from + to -.
int root(sunrealtype, N_Vector y, sunrealtype* g, void*) {
  g[0] = NV_Ith_S(y, 0);
  return 0;
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + what + " failed with flag " + std::to_string(flag));
}
}  // namespace

double hertz_max_approach_m(const HertzSphereOnPlate& s) {
  const double k = (4.0 / 3.0) * s.effective_modulus_Pa * std::sqrt(s.radius_m);
  return std::pow(5.0 * s.mass_kg * s.speed_m_s * s.speed_m_s / (4.0 * k), 0.4);
}

double hertz_contact_time_closed_form_s(const HertzSphereOnPlate& s) {
  return 2.943275 * hertz_max_approach_m(s) / s.speed_m_s;
}

HertzReference integrate_hertz_reference(const HertzSphereOnPlate& s,
                                         const std::vector<double>& sample_times_s) {
  const double k = (4.0 / 3.0) * s.effective_modulus_Pa * std::sqrt(s.radius_m);
  OdeData data{k / s.mass_kg};
  HertzReference out;
  out.max_approach_m = hertz_max_approach_m(s);
  out.contact_time_closed_form_s = hertz_contact_time_closed_form_s(s);

  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  N_Vector y = N_VNew_Serial(2, ctx);
  NV_Ith_S(y, 0) = 0.0;
  NV_Ith_S(y, 1) = s.speed_m_s;
  void* mem = CVodeCreate(CV_BDF, ctx);
  SUNMatrix A = SUNDenseMatrix(2, 2, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  try {
    check(CVodeInit(mem, rhs, 0.0, y), "CVodeInit");
    // Tolerances relative to the problem's own scales (x_max, v).
    N_Vector abstol = N_VNew_Serial(2, ctx);
    NV_Ith_S(abstol, 0) = 1e-10 * out.max_approach_m;
    NV_Ith_S(abstol, 1) = 1e-10 * s.speed_m_s;
    check(CVodeSVtolerances(mem, 1e-10, abstol), "CVodeSVtolerances");
    check(CVodeSetUserData(mem, &data), "CVodeSetUserData");
    check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
    check(CVodeSetMaxNumSteps(mem, 100000), "CVodeSetMaxNumSteps");
    check(CVodeRootInit(mem, 1, root), "CVodeRootInit");
    int direction = -1;
    check(CVodeSetRootDirection(mem, &direction), "CVodeSetRootDirection");
    // Past the closed-form contact time the sphere has left the plate.
    const double t_end = 1.5 * out.contact_time_closed_form_s;
    double t = 0.0;
    out.contact_time_s = NAN;
    // Step the ODE to each sample time; the rebound root stops it.
    for (double ts : sample_times_s) {
      double x = 0.0;
      if (ts <= 0.0 || !std::isnan(out.contact_time_s) || ts > t_end) {
        x = 0.0;
      } else {
        const int flag = CVode(mem, ts, y, &t, CV_NORMAL);
        check(flag, "CVode");
        if (flag == CV_ROOT_RETURN) {
          out.contact_time_s = t;
          x = 0.0;
        } else {
          x = std::max(0.0, NV_Ith_S(y, 0));
        }
      }
      out.time_s.push_back(ts);
      out.approach_m.push_back(x);
      out.elastic_energy_J.push_back(0.4 * k * x * x * std::sqrt(x));
    }
    if (std::isnan(out.contact_time_s)) {  // samples ended before the rebound: finish the ODE
      while (true) {
        const int flag = CVode(mem, t_end, y, &t, CV_NORMAL);
        check(flag, "CVode");
        if (flag == CV_ROOT_RETURN || t >= t_end) {
          out.contact_time_s = flag == CV_ROOT_RETURN ? t : NAN;
          break;
        }
      }
    }
    N_VDestroy(abstol);
  } catch (...) {
    CVodeFree(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
    throw;
  }
  CVodeFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return out;
}

}  // namespace fragsim::scenes
