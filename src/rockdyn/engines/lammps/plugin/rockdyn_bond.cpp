// rockdyn's bond law for LAMMPS: YADE's CohFrictPhys bond (Law2_ScGeom6D_CohFrictPhys_CohesionMoment without
// a moment law, Ig2_Sphere_Sphere_ScGeom6D with avoidGranularRatcheting) and its frictional contact as a
// LAMMPS plugin, so that both engines run the same rock.  Written for rockdyn from YADE's documented law; no
// LAMMPS or YADE source is copied in.  Built by `python -m rockdyn.engines.lammps.plugin` (make setup) against the PyPI lammps wheel
// named in ROCKDYN_LAMMPS_VERSION, and refused at load by any other LAMMPS.
//
// Styles:
//   bond_style rockdyn/cohfrict               the bond law (needs newton_bond off, atom_style bpm/sphere,
//                                             special_bonds lj 0 1 1 coul 1 1 1, fix ... UPDATE_SPECIAL_BONDS
//                                             and a per-atom history array: fix ... property/atom d2_rockdyn_bond N)
//   bond_coeff T kn ks tensile cohesion tan_friction fragile [rupture [pretension]]
//                                             (N/m, N/m, N, N, -, 1 brittle / 0 plastic, m: the plastic
//                                             elongation at which a plastic bond parts; absent or < 0: never;
//                                             N: the tension a new bond starts with, d0 = d - pretension / kn)
//   bond_coeff T grout k strength             a grout link instead (N/m, N): see "Grout" below
//   compute ID all rockdyn/breaks             global vector: bonds broken in tension, in shear (since the start)
//   compute ID all rockdyn/ledger             global vector: energy dissipated since the start (J): [1] Coulomb
//                                             slip of the bonds, [2] of the contacts, [3] plastic flow of bonds in
//                                             tension (tensile x the growth of d0), [4] grout slip
//   pair_style rockdyn/contact [ratchet yes|no]
//   pair_coeff I J young poisson tan_friction the contacts of particles not bonded: see "Contacts" below (Pa, the
//                                             ks/kn ratio, -; sets the types I..J of the range's diagonal; needs
//                                             fix ... property/atom d2_rockdyn_contact (8 x contacts a particle))
//   rockdyn_write_bonds FILE                  every bond ever made: tag1 tag2 state time peak plastic fn fs work
//                                             (state 0 intact, 1 broken in tension, 2 broken in shear; time of the
//                                             break, s; the largest tension it carried, N; its plastic elongation,
//                                             m; its last normal force, compression positive, and shear force, N;
//                                             a grout link: its force |F| as fn, fs 0, the energy its slip
//                                             dissipated as work, J; removed bonds: fn = fs = 0)
//   fix ID group rockdyn/freefield [t0 kx ky polx poly speed origin ppv frequency cycles zcT A00 A01 A10 A11]
//                                             the free-field viscous boundary's force on each particle of the
//                                             group (N), from its per-particle values d_fsx d_fsy (static force,
//                                             N), d_lnx d_lny (sum of L n, m), d_cxx d_cxy d_cyy (dashpots, N s/m),
//                                             d_x0 d_y0 (initial position, m); with no arguments the static force
//                                             and the dashpots on the particle's velocity, fs - C v; with them a
//                                             plane wave as well: t0 (s, a number or v_name of an equal-style
//                                             variable, read to 15 digits), unit direction k and polarisation,
//                                             speed c (m/s), origin (m, along k), peak particle velocity (m/s),
//                                             frequency (Hz), cycles (0: one 1 - cos pulse, else that many sine
//                                             cycles), rho c T (kg/m s) and the stress per unit velocity A (row-major):
//                                               tau = t - t0 - (k . x0 - origin) / c
//                                             (t: LAMMPS's `time` when the fix first ran, then counted in steps)
//                                               vin = 0.5 ppv (1 - cos 2 pi f tau) on [0, 1/f], or
//                                                     ppv sin 2 pi f tau on [0, cycles/f]; 0 elsewhere
//                                               f = fs - rho c T vin A (lnx, lny) + C (vin pol - v)
//                                             and, after them, `column spacing length rho alpha probe`: the damped
//                                             free field (dynamic.damping > 0; yade_scripts/drift2d.py, Column): a
//                                             1D column of the rock along k, nodes about `spacing` apart over
//                                             `length` (m; mass rho h per unit area, springs rho c^2 / h), the
//                                             incident wave's stress 2 rho c vin - rho c v at its base (place 0 =
//                                             origin), a dashpot at its top, local damping alpha on its nodes,
//                                             stepped once a step; a particle at place s = k . x0 - origin takes
//                                             the column's velocity vff and stress sff (compression positive) there:
//                                               f = fs - T sff A (lnx, lny) + C (vff pol - v),  T = zcT / (rho c)
//                                             and, last, `spring`: the far field's springs d_kxx d_kxy d_kyy (N/m) on
//                                             the displacement since the fix's first setup (kept in d_xs d_ys) less
//                                             the free field's (pulse or column) along pol:  f -= K (x - xs - pol u)
//                                             The fix's scalar: the column's velocity at place `probe` (m/s);
//                                             its vector [1]: the work its forces did on the group so far (J),
//                                             each step's force over the displacement it drives
//   fix ID group rockdyn/ramp up|down start steps fx fy tz
//                                             a ramped force (N) and torque about z (N m) on each particle of the
//                                             group: the factor s/steps (up; 1 past the ramp) or 1 - s/steps
//                                             (down; 0 past it), s = step - start, to 15 digits; each value is
//                                             d_name (a per-particle property), f_A[k]-f_B[k] (the difference of
//                                             two per-atom fix arrays' columns, e.g. fix store/state) or NULL
//
// The law, per bond between particles 1 (lower id) and 2, n the unit vector from 1 to 2, d their distance:
//   Fn = kn (d0 - d)           compression positive; d0 the distance when the bond was first computed
//   a brittle bond breaks in tension when -Fn > tensile (it is then removed at once, carrying no force);
//   shear force Fs (on 2): incremental, rotated with the normal, Fs -= ks dus, with
//   dus = dt [ (v2 - v1) (r1 + r2) / d - w2 x (r2 n) - w1 x (r1 n) ]_tangential;
//   |Fs| > max(0, cohesion + Fn tan_friction) -> a brittle bond breaks in shear: it keeps kn, ks and its
//   friction as a cohesionless contact (Fs capped at max(0, Fn tan_friction)) until it goes into tension,
//   when it is removed; a plastic bond slides at max(0, cohesion + Fn tan_friction) and yields in tension at
//   `tensile` (d0 moves), and parts (is removed, broken in tension) once d0 has moved by more than `rupture`
//   from its first value (YADE's unpMax), else never.  A sliding bond in tension carries no normal force that
//   step.
//   Forces: -(Fn n + Fs) on 1, +(Fn n + Fs) on 2, applied at the contact point x1 + (r1 - (r1 + r2 - d)/2) n.
// A removed bond leaves the particles' special list (UPDATE_SPECIAL_BONDS), so the pair style takes over.
// The energy the cap on Fs takes is summed (compute rockdyn/ledger), as the contacts' below. The shear force
// advances once a step: a run's setup recomputing a step already taken does not advance it again.
//
// Contacts (pair_style rockdyn/contact): YADE's new contact of rockdyn's bond material, a pair touching (d < r1 +
// r2) and not bonded (special lj 0): Fn = kn (r1 + r2 - d), the bond's shear force increment and rotation above,
// |Fs| capped at Fn tan_friction (the energy the cap takes, (|Fs trial| - limit) limit / ks, is YADE's
// plasticDissipation), forces and torques as a bond's; per pair, as Ip2_CohFrictMat_CohFrictMat_CohFrictPhys:
//   kn = 2 E1 r1 E2 r2 / (E1 r1 + E2 r2),  ks = 2 E1 r1 v1 E2 r2 v2 / (E1 r1 v1 + E2 r2 v2),  tan of the smaller angle.
// Each particle keeps its contacts' shear force in slots (partner, the step last computed, Fs, the normal): a
// slot not computed last step is a contact that opened, free again. A pair split between ranks is computed on
// both (a newton-off neighbour list), each applying the forces on its own particle. A run's setup recomputing
// the forces of a step already taken applies that step's forces again without advancing the history.
//
// Grout (a bond type `grout k strength`: a rockbolt's grout between a bolt node and a rock particle, rockdyn's
// rdyade.Grout on YADE): a spring k from particle 1 to 2 in any direction of the plane, force-free at the
// distance vector e0 of its first computation, that slips at `strength` (kinematic slip s, a return mapping):
//   e = (x2 - x1) - e0 - s;  |k e| > strength -> s += (1 - strength / (k |e|)) e, e scaled to strength / k;
//   force -k e on 2, +k e on 1, at the centres (no torque); the slip's work strength x |ds| is summed.
// Never removed. Not the cohesive law above: that cancels a bond's tension while it slides in shear, so a link
// slipping at an angle to its own axis would have its pull switched off and on from step to step.

#include "atom.h"
#include "bond.h"
#include "comm.h"
#include "compute.h"
#include "command.h"
#include "domain.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "lammps.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "input.h"
#include "update.h"
#include "variable.h"
#include "utils.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#ifndef ROCKDYN_LAMMPS_VERSION
#error "build with -DROCKDYN_LAMMPS_VERSION=\"<the lammps version string>\" (python -m rockdyn.engines.lammps.plugin)"
#endif

namespace LAMMPS_NS {
// the one method rockdyn calls on BPM's fix (exported by liblammps): queue a broken pair for the special lists
class FixUpdateSpecialBonds : public Fix {
 public:
  void add_broken_bond(int, int);
};
}    // namespace LAMMPS_NS

using namespace LAMMPS_NS;

namespace {

// per-bond history, ndata doubles per bond slot of each atom (in the slot of each of its two particles): NCORE
// for the law, NDATA with the support's records (the history array's width says which; a run without support
// keeps NCORE). A slot is copied in and out with sizes known at compile time: copies of the run-time size were
// library calls that cost the rock's loop 8-17 % (drift.toml on one rank)
// (a grout link keeps e0 in H_FS, its slip in H_NPREV); H_FN the last normal force (grout: |F|), H_PEAK the
// largest tension (grout: |F|), H_WORK grout's slip work
enum { H_PARTNER, H_D0, H_FS, H_NPREV = H_FS + 3, H_STATE = H_NPREV + 3, H_TIME, H_D0FIRST, H_FN, H_PEAK, H_WORK, NDATA };
const int NCORE = H_FN;
enum { INTACT = 0, TENSION = 1, SHEAR = 2 };
const char *HISTORY = "rockdyn_bond";
// per-contact history of pair_style rockdyn/contact, CDATA doubles per contact slot of each particle: the
// partner's id, the step it was last computed, the shear force (N) and the normal then
enum { C_PARTNER, C_STAMP, C_FS, C_NPREV = C_FS + 3, CDATA = C_NPREV + 3 };
const char *CONTACTS = "rockdyn_contact";
const double PI = 3.14159265358979323846;    // the variable parser's PI (LAMMPS math_const.h, MY_PI)

struct Broken {    // a removed bond, logged on the rank that owned its lower-id particle
  double tag1, tag2, state, time, peak, plastic;
};

void cross_subtract(double *u, const double *w)    // u -= u x w
{
  const double c[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
  for (int k = 0; k < 3; k++) u[k] -= c[k];
}

void add_spin(double *vr, const double *w, const double *nrm, double arm)    // vr += w x (arm n)
{
  vr[0] += arm * (w[1] * nrm[2] - w[2] * nrm[1]);
  vr[1] += arm * (w[2] * nrm[0] - w[0] * nrm[2]);
  vr[2] += arm * (w[0] * nrm[1] - w[1] * nrm[0]);
}

// YADE's incremental shear force of a contact (ScGeom's update, then Law2's increment): Fs rotated from the last
// normal np to nrm (the approximate rotation, then the twist about it), np = nrm, and Fs -= ks dus with the
// relative velocity at the contact (avoidGranularRatcheting: (v2 - v1) (r1 + r2) / d and the radii as arms;
// else the contact point's arms); `fresh`: no rotation (a new contact)
void shear_increment(double *Fs, double *np, const double *nrm, bool fresh, double ks, double dt, double d, double ra,
                     double rb, const double *va, const double *vb, const double *wa, const double *wb, bool ratchet)
{
  if (!fresh) {
    const double axis[3] = {np[1] * nrm[2] - np[2] * nrm[1], np[2] * nrm[0] - np[0] * nrm[2],
                            np[0] * nrm[1] - np[1] * nrm[0]};
    cross_subtract(Fs, axis);
    const double twist = 0.5 * dt * (np[0] * (wa[0] + wb[0]) + np[1] * (wa[1] + wb[1]) + np[2] * (wa[2] + wb[2]));
    const double taxis[3] = {twist * np[0], twist * np[1], twist * np[2]};
    cross_subtract(Fs, taxis);
  }
  for (int k = 0; k < 3; k++) np[k] = nrm[k];
  const double pen = ra + rb - d, arm_a = ra - 0.5 * pen, arm_b = d - arm_a;    // contact point's arms
  const double alpha = ratchet ? (ra + rb) / d : 1.0;
  double vr[3];
  for (int k = 0; k < 3; k++) vr[k] = (vb[k] - va[k]) * alpha;
  add_spin(vr, wb, nrm, ratchet ? -rb : -arm_b);
  add_spin(vr, wa, nrm, ratchet ? -ra : -arm_a);
  const double vn = vr[0] * nrm[0] + vr[1] * nrm[1] + vr[2] * nrm[2];
  for (int k = 0; k < 3; k++) Fs[k] -= ks * (vr[k] - vn * nrm[k]) * dt;
}

// the energy a Coulomb slip dissipates when the trial shear force fs is brought back to `limit` (YADE's
// plasticDissipation: (trial - Fs) / ks . Fs), J
double slip_energy(double fs, double limit, double ks) { return ks > 0.0 ? (fs - limit) * limit / ks : 0.0; }

// a value tallied once per pair over the ranks: half for each particle this rank owns (a pair split between two
// ranks is computed on both, newton off)
double share(int a, int b, int nlocal) { return 0.5 * ((a < nlocal) + (b < nlocal)); }

class BondCohFrict : public Bond {
 public:
  BondCohFrict(LAMMPS *lmp) : Bond(lmp)
  {
    partial_flag = 1;    // bonds are removed during the run
    writedata = 0;
    single_extra = 4;
    svector = new double[4];
  }
  ~BondCohFrict() override
  {
    delete[] svector;
    if (allocated) {
      memory->destroy(setflag);
      memory->destroy(kn);
      memory->destroy(ks);
      memory->destroy(tensile);
      memory->destroy(cohesion);
      memory->destroy(tanphi);
      memory->destroy(fragile);
      memory->destroy(rupture);
      memory->destroy(grout);
      memory->destroy(pretension);
    }
  }

  // `bond_style rockdyn/cohfrict` or `... ratchet no`: YADE's avoidGranularRatcheting (default yes: the
  // relative velocity from the radii and (v2 - v1) (r1 + r2) / d; no: from the contact point's arms)
  void settings(int narg, char **arg) override
  {
    if (narg == 2 && std::strcmp(arg[0], "ratchet") == 0)
      avoid_ratcheting = utils::logical(FLERR, arg[1], false, lmp);
    else if (narg != 0)
      error->all(FLERR, "bond_style rockdyn/cohfrict [ratchet yes|no]");
  }

  void coeff(int narg, char **arg) override
  {
    if (narg >= 2 && std::strcmp(arg[1], "grout") == 0) {
      if (narg != 4) error->all(FLERR, "bond_coeff rockdyn/cohfrict: T grout k strength");
      if (!allocated) allocate();
      int ilo, ihi;
      utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);
      const double k = utils::numeric(FLERR, arg[2], false, lmp), strength = utils::numeric(FLERR, arg[3], false, lmp);
      if (k <= 0.0 || strength < 0.0) error->all(FLERR, "bond_coeff rockdyn/cohfrict: grout k > 0, strength >= 0");
      for (int t = ilo; t <= ihi; t++) {
        kn[t] = k;
        pretension[t] = 0.0;
        cohesion[t] = strength;
        ks[t] = tensile[t] = tanphi[t] = 0.0;
        fragile[t] = 0;
        rupture[t] = -1.0;
        grout[t] = 1;
        setflag[t] = 1;
      }
      return;
    }
    if (narg < 7 || narg > 9)
      error->all(FLERR, "bond_coeff rockdyn/cohfrict: T kn ks tensile cohesion tan_friction fragile [rupture [pretension]] "
                        "(7 to 9 values)");
    if (!allocated) allocate();
    int ilo, ihi;
    utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);
    double v[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0};
    for (int k = 0; k < narg - 1; k++) v[k] = utils::numeric(FLERR, arg[k + 1], false, lmp);
    if (v[0] < 0.0 || v[1] < 0.0 || v[2] < 0.0 || v[3] < 0.0 || v[4] < 0.0 || v[7] < 0.0)
      error->all(FLERR, "bond_coeff rockdyn/cohfrict: kn, ks, tensile, cohesion, tan_friction, pretension >= 0");
    if (v[7] > 0.0 && (v[0] <= 0.0 || v[7] >= v[2]))
      error->all(FLERR, "bond_coeff rockdyn/cohfrict: a pretension needs kn > 0 and stays below the tensile strength");
    for (int t = ilo; t <= ihi; t++) {
      kn[t] = v[0];
      ks[t] = v[1];
      tensile[t] = v[2];
      cohesion[t] = v[3];
      tanphi[t] = v[4];
      fragile[t] = v[5] != 0.0 ? 1 : 0;
      rupture[t] = v[6];
      pretension[t] = v[7];
      grout[t] = 0;
      setflag[t] = 1;
    }
  }

  void init_style() override
  {
    if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
      error->all(FLERR, "bond_style rockdyn/cohfrict needs finite-size spheres with spin (atom_style bpm/sphere)");
    if (force->newton_bond) error->all(FLERR, "bond_style rockdyn/cohfrict needs newton_bond off (newton on off)");
    if (!comm->ghost_velocity) error->all(FLERR, "bond_style rockdyn/cohfrict needs comm_modify vel yes");
    int flag, cols;
    index = atom->find_custom(HISTORY, flag, cols);
    if (index < 0 || flag != 1 || (cols != atom->bond_per_atom * NDATA && cols != atom->bond_per_atom * NCORE))
      error->all(FLERR, "bond_style rockdyn/cohfrict needs `fix ID all property/atom d2_{} N`, N = bond_per_atom x "
                        "{} ({}), or x {} with the support's records ({})", HISTORY, NCORE, atom->bond_per_atom * NCORE,
                 (int) NDATA, atom->bond_per_atom * (int) NDATA);
    ndata = cols / atom->bond_per_atom;
    for (int t = 1; t <= atom->nbondtypes; t++)
      if (setflag[t] && grout[t] && ndata < NDATA)
        error->all(FLERR, "rockdyn/cohfrict: a grout bond type needs the history with the support's records (x {})",
                   (int) NDATA);
    auto fixes = modify->get_fix_by_style("UPDATE_SPECIAL_BONDS");
    if (fixes.size() != 1)
      error->all(FLERR, "bond_style rockdyn/cohfrict needs one `fix ID all UPDATE_SPECIAL_BONDS`");
    special = static_cast<FixUpdateSpecialBonds *>(fixes[0]);
  }

  void compute(int eflag, int vflag) override
  {
    ev_init(eflag, vflag);
    double **x = atom->x, **v = atom->v, **f = atom->f;
    double **omega = atom->omega, **torque = atom->torque;
    double *radius = atom->radius;
    tagint *tag = atom->tag;
    double **hist = atom->darray[index];
    const int nlocal = atom->nlocal;
    const double dt = update->dt, now = update->atime + (update->ntimestep - update->atimestep) * dt;
    int **bondlist = neighbor->bondlist;
    if (slots.size() < 2 * (size_t) neighbor->nbondlist) slots.resize(2 * (size_t) neighbor->nbondlist, 0);
    // a run's setup computing the forces of a step already taken (`run ... pre no`, a stage loop's next `run`):
    // the histories hold that step's state, so the shear force is not advanced again (once a step, however the
    // run is cut into pieces)
    const bool again = update->ntimestep == computed_step;
    computed_step = update->ntimestep;

    const int nbond = neighbor->nbondlist;
    for (int n = 0; n < nbond; n++) {
      if (n + AHEAD < nbond) prefetch_bond(bondlist[n + AHEAD], &slots[2 * (n + AHEAD)], nlocal);
      const int type = bondlist[n][2];
      if (type <= 0) continue;
      int a = bondlist[n][0], b = bondlist[n][1];
      if (tag[a] > tag[b]) std::swap(a, b);    // 1 = lower id: both ranks of a split bond compute alike
      int &slot_a = slots[2 * n], &slot_b = slots[2 * n + 1];
      double *ha = a < nlocal ? history(a, tag[b], slot_a) : nullptr;
      double *hb = b < nlocal ? history(b, tag[a], slot_b) : nullptr;
      double *h = ha ? ha : hb;

      double del[3] = {x[b][0] - x[a][0], x[b][1] - x[a][1], x[b][2] - x[a][2]};
      const double d = std::sqrt(del[0] * del[0] + del[1] * del[1] + del[2] * del[2]);
      if (d <= 0.0) error->one(FLERR, "rockdyn/cohfrict: particles {} and {} at the same place", tag[a], tag[b]);
      const double nrm[3] = {del[0] / d, del[1] / d, del[2] / d};
      const bool fresh = h == nullptr;
      double H[NDATA];
      if (fresh) {    // first computed: force-free at the present distance (YADE's unp = penetrationDepth), or
                      // pulling its pretension (YADE's unp + pretension / kn)
        H[H_D0] = pretension[type] > 0.0 ? d - pretension[type] / kn[type] : d;
        H[H_D0FIRST] = H[H_D0];
        for (int k = 0; k < 3; k++) H[H_FS + k] = grout[type] ? del[k] : 0.0, H[H_NPREV + k] = grout[type] ? 0.0 : nrm[k];
        H[H_STATE] = INTACT;
        H[H_TIME] = -1.0;
        H[H_FN] = H[H_PEAK] = H[H_WORK] = 0.0;
      } else if (ndata == NDATA) {    // sizes known at compile time: inlined copies, not memcpy calls
        std::memcpy(H, h, NDATA * sizeof(double));
      } else {
        std::memcpy(H, h, NCORE * sizeof(double));
        H[H_FN] = H[H_PEAK] = H[H_WORK] = 0.0;
      }
      if (grout[type]) {
        grout_link(type, a, b, nlocal, del, H, ha, hb, slot_a, slot_b, eflag);
        continue;
      }

      const double ra = radius[a], rb = radius[b];
      double Fn = kn[type] * (H[H_D0] - d);
      const bool intact = H[H_STATE] == INTACT;
      const double T = intact ? tensile[type] : 0.0, C = intact ? cohesion[type] : 0.0;
      const bool brittle = fragile[type] || !intact;
      if (-Fn > T) {
        if (brittle) {    // broken in tension (intact) or pulled apart after breaking in shear: removed
          remove(n, a, b, intact ? TENSION : (int) H[H_STATE], intact ? now : H[H_TIME],
                 std::max(H[H_PEAK], T), H[H_D0] - H[H_D0FIRST]);
          continue;
        }
        Fn = -T;    // a plastic bond yields in tension (kn > 0 here: -Fn > T >= 0)
        const double d0 = d - T / kn[type];
        ledger[FLOW] += share(a, b, nlocal) * T * (d0 - H[H_D0]);
        H[H_D0] = d0;
        if (rupture[type] >= 0.0 && H[H_D0] - H[H_D0FIRST] > rupture[type]) {    // it parts (YADE's unpMax)
          remove(n, a, b, TENSION, now, T, H[H_D0] - H[H_D0FIRST]);
          continue;
        }
      }
      // the shear force, rotated with the normal, and its increment
      double *Fs = H + H_FS;
      if (!again)
        shear_increment(Fs, H + H_NPREV, nrm, fresh, ks[type], dt, d, ra, rb, v[a], v[b], omega[a], omega[b],
                        avoid_ratcheting);
      const double pen = ra + rb - d, arm_a = ra - 0.5 * pen, arm_b = d - arm_a;    // contact point's arms
      double fs = std::sqrt(Fs[0] * Fs[0] + Fs[1] * Fs[1] + Fs[2] * Fs[2]);
      double limit = std::max(0.0, C + Fn * tanphi[type]);
      double fnormal = Fn;
      if (fs > limit) {
        if (fragile[type] && intact) {    // broken in shear: a cohesionless frictional contact from now on
          H[H_STATE] = SHEAR;
          H[H_TIME] = now;
          count_break(a, SHEAR);
          limit = std::max(0.0, Fn * tanphi[type]);
        }
        ledger[SLIP] += share(a, b, nlocal) * slip_energy(fs, limit, ks[type]);
        for (int k = 0; k < 3; k++) Fs[k] *= limit / fs;
        fs = limit;
        if (Fn < 0.0) fnormal = 0.0;
      } else if (again && Fn < 0.0 && fs >= limit * (1.0 - 1e-9)) {
        fnormal = 0.0;    // it slid when this step was first computed (its Fs was brought onto the limit then)
      }
      H[H_FN] = fnormal;
      H[H_PEAK] = std::max(H[H_PEAK], -fnormal);
      if (a < nlocal) store(ha ? ha : claim(a, tag[b], slot_a), H, tag[b]);
      if (b < nlocal) store(hb ? hb : claim(b, tag[a], slot_b), H, tag[a]);

      // forces (on 2; minus on 1) at the contact point, and their torques
      const double F[3] = {fnormal * nrm[0] + Fs[0], fnormal * nrm[1] + Fs[1], fnormal * nrm[2] + Fs[2]};
      const double nxF[3] = {nrm[1] * F[2] - nrm[2] * F[1], nrm[2] * F[0] - nrm[0] * F[2],
                             nrm[0] * F[1] - nrm[1] * F[0]};
      if (a < nlocal)
        for (int k = 0; k < 3; k++) f[a][k] -= F[k], torque[a][k] -= arm_a * nxF[k];
      if (b < nlocal)
        for (int k = 0; k < 3; k++) f[b][k] += F[k], torque[b][k] -= arm_b * nxF[k];
      if (evflag) {
        const double e = eflag ? (kn[type] > 0.0 ? 0.5 * Fn * Fn / kn[type] : 0.0) +
                                     (ks[type] > 0.0 ? 0.5 * fs * fs / ks[type] : 0.0) : 0.0;
        ev_tally_xyz(a, b, nlocal, 0, e, -F[0], -F[1], -F[2], -del[0], -del[1], -del[2]);
      }
    }
  }

  double equilibrium_distance(int /*type*/) override { return 0.0; }    // bond lengths are per bond
  bool is_grout(int type) const { return type > 0 && grout[type]; }
  void write_restart(FILE *) override { error->all(FLERR, "rockdyn/cohfrict writes no restart files"); }
  void read_restart(FILE *) override { error->all(FLERR, "rockdyn/cohfrict reads no restart files"); }
  // compute bond/local ... b1 b2 b3 b4: the bond's force on its lower-id particle (N) and its state (0 intact,
  // 2 broken in shear, still a frictional contact), as of the last force computation
  double single(int type, double rsq, int i, int j, double &fforce) override
  {
    fforce = 0.0;
    for (int k = 0; k < 4; k++) svector[k] = 0.0;
    if (atom->tag[i] > atom->tag[j]) std::swap(i, j);
    const double *h = i < atom->nlocal ? history(i, atom->tag[j]) : history(j, atom->tag[i]);
    if (!h || type <= 0) return 0.0;
    if (grout[type]) {    // the link's force on 1, +k e; no normal force
      double **x = atom->x;
      for (int k = 0; k < 3; k++) svector[k] = kn[type] * (x[j][k] - x[i][k] - h[H_FS + k] - h[H_NPREV + k]);
      return 0.5 * h[H_FN] * h[H_FN] / kn[type];
    }
    const double d = std::sqrt(rsq), Fn = kn[type] * (h[H_D0] - d);
    double **x = atom->x;
    for (int k = 0; k < 3; k++) svector[k] = -(Fn * (x[j][k] - x[i][k]) / d + h[H_FS + k]);
    svector[3] = h[H_STATE];
    fforce = Fn / d;
    return kn[type] > 0.0 ? 0.5 * Fn * Fn / kn[type] : 0.0;
  }

  // the two counts (tension, shear) of bonds broken on this rank, and the log of removed bonds
  double broken[3] = {0.0, 0.0, 0.0};
  // energy (J) this rank's share of the bonds dissipated since the start: shear slip (Coulomb, intact plastic
  // bonds and those broken in shear), plastic flow in tension (tensile x d0's growth), grout slip (strength x |ds|)
  enum { SLIP, FLOW, GROUT };
  double ledger[3] = {0.0, 0.0, 0.0};
  bigint computed_step = -1;    // the step the forces were last computed at
  std::vector<Broken> removed;
  int index = -1;
  int ndata = NCORE;    // doubles per history slot (init_style: the array's width)

  // a bond's history is found by the partner's id among the particle's slots, not by the bond's place in the
  // particle's bond list (delete_atoms ... bond yes reorders that list)
  double *history(int i, tagint partner)
  {
    double *row = atom->darray[index][i];
    for (int s = 0; s < atom->bond_per_atom; s++)
      if (row[s * ndata + H_PARTNER] == (double) partner) return row + s * ndata;
    return nullptr;
  }

  // the same, first trying the slot `slot` (where this bond list entry found it last step) and keeping where it
  // was found there: a particle's slots hold distinct partners (a slot is claimed only for a partner none
  // holds), so a match at `slot` is the one the search would find; a new bond list (LAMMPS rebuilds it on
  // reneighboring and setup: neighbor.cpp, ntopo_bond_*.cpp), a migrated or re-sorted particle, only miss once
  double *history(int i, tagint partner, int &slot)
  {
    double *row = atom->darray[index][i];
    if (row[slot * ndata + H_PARTNER] == (double) partner) return row + slot * ndata;
    for (int s = 0; s < atom->bond_per_atom; s++)
      if (row[s * ndata + H_PARTNER] == (double) partner) {
        slot = s;
        return row + s * ndata;
      }
    return nullptr;
  }

 private:
  std::vector<int> slots;    // per bond list entry: the history slot of its lower-id particle, of the other
  // The bond list walks the particles in order, their partners scattered: a partner's history (bond_per_atom
  // x ndata doubles per particle, beyond the caches for a large model) and its x, v, omega, f, torque are a
  // memory access away, which the long loop body cannot overlap with the next bond's.  They are fetched AHEAD
  // bonds early, the history where the slots found last step say it is (a hint only: a wrong slot costs a
  // wasted fetch, never a different result).  LAMMPS's per-atom arrays are one block each (memory.h, create
  // and grow of a double **), so particle i's row is at [0][3 i].
  static constexpr int AHEAD = 8;
  void prefetch_bond(const int *entry, const int *slot, int nlocal) const
  {
    int a = entry[0], b = entry[1];
    const tagint *tag = atom->tag;
    if (tag[a] > tag[b]) std::swap(a, b);
    double **hist = atom->darray[index];
    for (int k = 0; k < 2; k++) {
      const int i = k ? b : a;
      if (i >= nlocal) continue;
      prefetch(&atom->x[0][3 * i]);
      prefetch(&atom->v[0][3 * i]);
      prefetch(&atom->omega[0][3 * i]);
      prefetch(&atom->f[0][3 * i]);
      prefetch(&atom->torque[0][3 * i]);
      const char *h = reinterpret_cast<const char *>(hist[i] + slot[k] * ndata);
      prefetch(h);    // a slot's ndata doubles span up to three cache lines
      prefetch(h + 64);
      prefetch(h + ndata * sizeof(double) - 1);
    }
  }
  // a cache-line fetch into all levels; on x86 as the instruction itself: g++ 12 -O2 dropped __builtin_prefetch
  // from this loop (objdump showed no prefetcht0)
  static void prefetch(const void *p)
  {
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char *>(p)));
#else
    __builtin_prefetch(p);
#endif
  }

  double *kn = nullptr, *ks = nullptr, *tensile = nullptr, *cohesion = nullptr, *tanphi = nullptr;
  int *fragile = nullptr, *grout = nullptr;
  double *rupture = nullptr, *pretension = nullptr;
  bool avoid_ratcheting = true;
  FixUpdateSpecialBonds *special = nullptr;

  void allocate()
  {
    allocated = 1;
    const int np1 = atom->nbondtypes + 1;
    memory->create(kn, np1, "rockdyn:kn");
    memory->create(ks, np1, "rockdyn:ks");
    memory->create(tensile, np1, "rockdyn:tensile");
    memory->create(cohesion, np1, "rockdyn:cohesion");
    memory->create(tanphi, np1, "rockdyn:tanphi");
    memory->create(fragile, np1, "rockdyn:fragile");
    memory->create(rupture, np1, "rockdyn:rupture");
    memory->create(grout, np1, "rockdyn:grout");
    memory->create(pretension, np1, "rockdyn:pretension");
    memory->create(setflag, np1, "rockdyn:setflag");
    for (int i = 1; i < np1; i++) setflag[i] = 0, grout[i] = 0, pretension[i] = 0.0;
  }

  // a grout link (see "Grout" in the header), its history H (e0 in H_FS, slip in H_NPREV) stored back
  void grout_link(int type, int a, int b, int nlocal, const double *del, double *H, double *ha, double *hb,
                  int &slot_a, int &slot_b, int eflag)
  {
    double **f = atom->f;
    tagint *tag = atom->tag;
    const double k = kn[type], strength = cohesion[type];
    double e[3];
    for (int c = 0; c < 3; c++) e[c] = del[c] - H[H_FS + c] - H[H_NPREV + c];
    double force = k * std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (force > strength) {    // slip: back onto the strength
      const double scale = strength / force;
      double ds = 0.0;
      for (int c = 0; c < 3; c++) {
        const double step = (1.0 - scale) * e[c];
        H[H_NPREV + c] += step;
        ds += step * step;
        e[c] *= scale;
      }
      H[H_WORK] += strength * std::sqrt(ds);
      ledger[GROUT] += share(a, b, atom->nlocal) * strength * std::sqrt(ds);
      force = strength;
    }
    H[H_FN] = force;
    H[H_PEAK] = std::max(H[H_PEAK], force);
    if (a < nlocal) store(ha ? ha : claim(a, tag[b], slot_a), H, tag[b]);
    if (b < nlocal) store(hb ? hb : claim(b, tag[a], slot_b), H, tag[a]);
    const double F[3] = {k * e[0], k * e[1], k * e[2]};    // on 1; -F on 2
    if (a < nlocal)
      for (int c = 0; c < 3; c++) f[a][c] += F[c];
    if (b < nlocal)
      for (int c = 0; c < 3; c++) f[b][c] -= F[c];
    if (evflag)
      ev_tally_xyz(a, b, nlocal, 0, eflag ? 0.5 * force * force / k : 0.0, F[0], F[1], F[2], -del[0], -del[1], -del[2]);
  }

  // a free slot (its index in `slot`): unused, or left by a bond no longer in the list
  double *claim(int i, tagint partner, int &slot)
  {
    double *row = atom->darray[index][i];
    for (int s = 0; s < atom->bond_per_atom; s++) {
      const double p = row[s * ndata + H_PARTNER];
      bool listed = false;
      for (int m = 0; m < atom->num_bond[i] && p != 0.0; m++) listed |= (double) atom->bond_atom[i][m] == p;
      if (!listed) {
        slot = s;
        return row + s * ndata;
      }
    }
    error->one(FLERR, "rockdyn/cohfrict: no free history slot for the bond {}-{}", atom->tag[i], partner);
    return nullptr;
  }

  void store(double *slot, const double *H, tagint partner)
  {
    if (ndata == NDATA)
      std::memcpy(slot, H, NDATA * sizeof(double));
    else
      std::memcpy(slot, H, NCORE * sizeof(double));
    slot[H_PARTNER] = (double) partner;
  }

  void count_break(int a, int mode)    // counted once: on the rank owning particle 1
  {
    if (a < atom->nlocal) broken[mode] += 1.0;
  }

  // a bond removed: logged, dropped from both particles' bond lists (with its history), from the special
  // lists (the pair style takes over), and from this step's bond list
  void remove(int n, int a, int b, int mode, double when, double peak, double plastic)
  {
    tagint *tag = atom->tag;
    if (mode == TENSION) count_break(a, TENSION);
    if (a < atom->nlocal) removed.push_back({(double) tag[a], (double) tag[b], (double) mode, when, peak, plastic});
    drop(a, tag[b]);
    drop(b, tag[a]);
    special->add_broken_bond(a, b);
    neighbor->bondlist[n][2] = 0;
  }

  void drop(int i, tagint partner)
  {
    if (i >= atom->nlocal) return;
    int *num = atom->num_bond;
    for (int m = 0; m < num[i]; m++) {
      if (atom->bond_atom[i][m] != partner) continue;
      const int last = num[i] - 1;
      atom->bond_atom[i][m] = atom->bond_atom[i][last];
      atom->bond_type[i][m] = atom->bond_type[i][last];
      num[i]--;
      double *h = history(i, partner);
      if (h) std::memset(h, 0, ndata * sizeof(double));
      return;
    }
  }
};

BondCohFrict *the_bond(LAMMPS *lmp, const char *who)
{
  auto bond = dynamic_cast<BondCohFrict *>(lmp->force->bond);
  if (!bond) lmp->error->all(FLERR, "{} needs bond_style rockdyn/cohfrict", who);
  return bond;
}

// compute ID all rockdyn/breaks: [bonds broken in tension, in shear] over all ranks
class ComputeBreaks : public Compute {
 public:
  ComputeBreaks(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
  {
    if (narg != 3) error->all(FLERR, "compute rockdyn/breaks takes no arguments");
    vector_flag = 1;
    size_vector = 2;
    extvector = 1;
    vector = values;
  }
  void init() override { the_bond(lmp, "compute rockdyn/breaks"); }
  void compute_vector() override
  {
    invoked_vector = update->ntimestep;
    auto bond = the_bond(lmp, "compute rockdyn/breaks");
    MPI_Allreduce(bond->broken + 1, values, 2, MPI_DOUBLE, MPI_SUM, world);
  }

 private:
  double values[2] = {0.0, 0.0};
};

// pair_style rockdyn/contact [ratchet yes|no]: contacts of particles not bonded (or bonded no longer), YADE's
// contact of rockdyn's bond material (a new interaction of Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, no
// cohesion; the law of a bond broken in shear, force-free at touching): see "Contacts" in the header.
class PairContact : public Pair {
 public:
  PairContact(LAMMPS *lmp) : Pair(lmp)
  {
    no_virial_fdotr_compute = 1;    // forces on owned particles only: the virial is tallied pair by pair
    finitecutflag = 1;
    single_extra = 4;
    svector = new double[4];
  }
  ~PairContact() override
  {
    delete[] svector;
    if (allocated) {
      memory->destroy(setflag);
      memory->destroy(cutsq);
      memory->destroy(young);
      memory->destroy(poisson);
      memory->destroy(tanphi);
    }
  }

  void settings(int narg, char **arg) override
  {
    if (narg == 2 && std::strcmp(arg[0], "ratchet") == 0)
      avoid_ratcheting = utils::logical(FLERR, arg[1], false, lmp);
    else if (narg != 0)
      error->all(FLERR, "pair_style rockdyn/contact [ratchet yes|no]");
  }

  // pair_coeff I J young poisson tan_friction: the material of types I..J (the diagonal I-I of the range);
  // a pair of types mixes as YADE does
  void coeff(int narg, char **arg) override
  {
    if (narg != 5) error->all(FLERR, "pair_coeff rockdyn/contact: I J young poisson tan_friction");
    if (!allocated) allocate();
    int ilo, ihi, jlo, jhi;
    utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
    utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
    const double E = utils::numeric(FLERR, arg[2], false, lmp), nu = utils::numeric(FLERR, arg[3], false, lmp),
                 mu = utils::numeric(FLERR, arg[4], false, lmp);
    if (E <= 0.0 || nu <= 0.0 || mu < 0.0)
      error->all(FLERR, "pair_coeff rockdyn/contact: young > 0, poisson (ks/kn) > 0, tan_friction >= 0");
    for (int t = std::max(ilo, jlo); t <= std::min(ihi, jhi); t++) {
      young[t] = E, poisson[t] = nu, tanphi[t] = mu;
      setflag[t][t] = 1;
    }
  }

  void init_style() override
  {
    if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag || !atom->rmass_flag)
      error->all(FLERR, "pair_style rockdyn/contact needs finite-size spheres with spin (atom_style bpm/sphere)");
    if (!comm->ghost_velocity) error->all(FLERR, "pair_style rockdyn/contact needs comm_modify vel yes");
    int flag, cols;
    index = atom->find_custom(CONTACTS, flag, cols);
    if (index < 0 || flag != 1 || cols <= 0 || cols % CDATA != 0)
      error->all(FLERR, "pair_style rockdyn/contact needs `fix ID all property/atom d2_{} N`, N = contacts per "
                        "particle x {}", CONTACTS, (int) CDATA);
    nslots = cols / CDATA;
    // a pair split between ranks is computed on both (the history lives with each particle), forces on owned ones
    neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_NEWTON_OFF);
    double rmax = 0.0;
    for (int i = 0; i < atom->nlocal; i++) rmax = std::max(rmax, atom->radius[i]);
    MPI_Allreduce(&rmax, &maxrad, 1, MPI_DOUBLE, MPI_MAX, world);
  }

  double init_one(int i, int j) override
  {
    if (!setflag[i][i] || !setflag[j][j])
      error->all(FLERR, "pair_style rockdyn/contact: pair_coeff {} {} and {} {} are needed", i, i, j, j);
    return 2.0 * maxrad;
  }

  void compute(int eflag, int vflag) override
  {
    ev_init(eflag, vflag);
    double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
    const double *radius = atom->radius, *special_lj = force->special_lj;
    const int *type = atom->type;
    const tagint *tag = atom->tag;
    const int nlocal = atom->nlocal;
    const double dt = update->dt, step = (double) update->ntimestep;
    for (int ii = 0; ii < list->inum; ii++) {
      const int i = list->ilist[ii];
      const int *jlist = list->firstneigh[i];
      for (int jj = 0; jj < list->numneigh[i]; jj++) {
        int j = jlist[jj];
        if (special_lj[sbmask(j)] == 0.0) continue;    // bonded
        j &= NEIGHMASK;
        const double radsum = radius[i] + radius[j];
        const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], dz = x[j][2] - x[i][2];
        if (dx * dx + dy * dy + dz * dz >= radsum * radsum) continue;
        int a = i, b = j;
        if (tag[a] > tag[b]) std::swap(a, b);    // 1 = lower id: both ranks of a split pair compute alike
        double *ha = a < nlocal ? find(a, tag[b], step) : nullptr;
        double *hb = b < nlocal ? find(b, tag[a], step) : nullptr;
        const double *h = live(ha, tag[b], step) ? ha : live(hb, tag[a], step);
        const bool fresh = h == nullptr;    // new, or opened since
        const bool again = !fresh && h[C_STAMP] == step;    // a run's setup at this step: this step's force again

        const double del[3] = {x[b][0] - x[a][0], x[b][1] - x[a][1], x[b][2] - x[a][2]};
        const double d = std::sqrt(del[0] * del[0] + del[1] * del[1] + del[2] * del[2]);
        if (d <= 0.0) error->one(FLERR, "rockdyn/contact: particles {} and {} at the same place", tag[a], tag[b]);
        const double nrm[3] = {del[0] / d, del[1] / d, del[2] / d};
        const double ra = radius[a], rb = radius[b], pen = ra + rb - d;
        const int ta = type[a], tb = type[b];
        double kn, ks;
        stiffness(ta, ra, tb, rb, kn, ks);
        const double Fn = kn * pen;
        double C[CDATA];
        if (fresh) {
          C[C_FS] = C[C_FS + 1] = C[C_FS + 2] = 0.0;
          for (int k = 0; k < 3; k++) C[C_NPREV + k] = nrm[k];
        } else {
          std::memcpy(C, h, CDATA * sizeof(double));
        }
        double *Fs = C + C_FS;
        if (!again) {
          shear_increment(Fs, C + C_NPREV, nrm, fresh, ks, dt, d, ra, rb, v[a], v[b], omega[a], omega[b],
                          avoid_ratcheting);
          double fs = std::sqrt(Fs[0] * Fs[0] + Fs[1] * Fs[1] + Fs[2] * Fs[2]);
          const double limit = Fn * std::min(tanphi[ta], tanphi[tb]);
          if (fs > limit) {
            friction += share(a, b, nlocal) * slip_energy(fs, limit, ks);
            for (int k = 0; k < 3; k++) Fs[k] *= limit / fs;
          }
        }
        C[C_STAMP] = step;
        if (a < nlocal) store(ha ? ha : claim(a, tag[b], step), C, tag[b]);
        if (b < nlocal) store(hb ? hb : claim(b, tag[a], step), C, tag[a]);

        const double arm_a = ra - 0.5 * pen, arm_b = d - arm_a;
        const double F[3] = {Fn * nrm[0] + Fs[0], Fn * nrm[1] + Fs[1], Fn * nrm[2] + Fs[2]};    // on 2
        const double nxF[3] = {nrm[1] * F[2] - nrm[2] * F[1], nrm[2] * F[0] - nrm[0] * F[2], nrm[0] * F[1] - nrm[1] * F[0]};
        if (a < nlocal)
          for (int k = 0; k < 3; k++) f[a][k] -= F[k], torque[a][k] -= arm_a * nxF[k];
        if (b < nlocal)
          for (int k = 0; k < 3; k++) f[b][k] += F[k], torque[b][k] -= arm_b * nxF[k];
        if (evflag) {
          const double fs2 = Fs[0] * Fs[0] + Fs[1] * Fs[1] + Fs[2] * Fs[2];
          const double e = eflag ? 0.5 * Fn * Fn / kn + 0.5 * fs2 / ks : 0.0;
          ev_tally_xyz(a, b, nlocal, 0, e, 0.0, -F[0], -F[1], -F[2], -del[0], -del[1], -del[2]);
        }
      }
    }
  }

  // compute pair/local: force = fforce (x_i - x_j) the normal force on i, p1-p3 the shear force on i, p4 its size
  // (N), as of the last force computation; the energy 0.5 Fn^2 / kn + 0.5 Fs^2 / ks (J)
  double single(int i, int j, int itype, int jtype, double rsq, double, double factor_lj, double &fforce) override
  {
    fforce = 0.0;
    for (int k = 0; k < 4; k++) svector[k] = 0.0;
    const double ri = atom->radius[i], rj = atom->radius[j], d = std::sqrt(rsq);
    if (factor_lj == 0.0 || d >= ri + rj || d <= 0.0) return 0.0;
    double kn, ks;
    stiffness(itype, ri, jtype, rj, kn, ks);
    const double Fn = kn * (ri + rj - d);
    fforce = Fn / d;
    const tagint ti = atom->tag[i], tj = atom->tag[j];
    const double step = (double) update->ntimestep;
    const double *h = i < atom->nlocal ? live(find(i, tj, step), tj, step) : live(find(j, ti, step), ti, step);
    double fs2 = 0.0;
    if (h) {
      const double sign = ti < tj ? -1.0 : 1.0;    // the history's force is on the higher id
      for (int k = 0; k < 3; k++) svector[k] = sign * h[C_FS + k], fs2 += h[C_FS + k] * h[C_FS + k];
      svector[3] = std::sqrt(fs2);
    }
    return 0.5 * Fn * Fn / kn + (ks > 0.0 ? 0.5 * fs2 / ks : 0.0);
  }

  double friction = 0.0;    // J this rank's share of the contacts dissipated in Coulomb slip since the start

 private:
  double *young = nullptr, *poisson = nullptr, *tanphi = nullptr;
  bool avoid_ratcheting = true;
  int index = -1, nslots = 0;
  double maxrad = 0.0;

  void allocate()
  {
    allocated = 1;
    const int np1 = atom->ntypes + 1;
    memory->create(setflag, np1, np1, "rockdyn/contact:setflag");
    memory->create(cutsq, np1, np1, "rockdyn/contact:cutsq");
    memory->create(young, np1, "rockdyn/contact:young");
    memory->create(poisson, np1, "rockdyn/contact:poisson");
    memory->create(tanphi, np1, "rockdyn/contact:tanphi");
    for (int i = 0; i < np1; i++) {
      young[i] = poisson[i] = tanphi[i] = 0.0;
      for (int j = 0; j < np1; j++) setflag[i][j] = 0;
    }
  }

  // kn, ks (N/m) of a contact between a particle of type ta, radius ra (m) and one of tb, rb: YADE's Ip2
  void stiffness(int ta, double ra, int tb, double rb, double &kn, double &ks) const
  {
    kn = 2.0 * young[ta] * ra * young[tb] * rb / (young[ta] * ra + young[tb] * rb);
    ks = 2.0 * young[ta] * ra * poisson[ta] * young[tb] * rb * poisson[tb] /
         (young[ta] * ra * poisson[ta] + young[tb] * rb * poisson[tb]);
  }

  // `slot` if it holds a contact with `partner` computed last step or this one (a contact still closed), else null
  static const double *live(const double *slot, tagint partner, double step)
  {
    return slot && slot[C_PARTNER] == (double) partner && slot[C_STAMP] >= step - 1.0 ? slot : nullptr;
  }

  // the particle's slot of its contact with `partner` (any age), else a free one (never used, or its contact
  // not computed last step: it has opened), else none
  double *find(int i, tagint partner, double step)
  {
    double *row = atom->darray[index][i], *free = nullptr;
    for (int s = 0; s < nslots; s++) {
      double *slot = row + s * CDATA;
      if (slot[C_PARTNER] == (double) partner) return slot;
      if (!free && (slot[C_PARTNER] == 0.0 || slot[C_STAMP] < step - 1.0)) free = slot;
    }
    return free;
  }
  double *claim(int i, tagint partner, double step)
  {
    double *slot = find(i, partner, step);
    if (!slot)
      error->one(FLERR, "rockdyn/contact: particle {} touches more than {} particles at once (the history array "
                        "d2_{} holds {} contacts a particle)", atom->tag[i], nslots, CONTACTS, nslots);
    return slot;
  }
  static void store(double *slot, const double *C, tagint partner)
  {
    std::memcpy(slot, C, CDATA * sizeof(double));
    slot[C_PARTNER] = (double) partner;
  }
};

// compute ID all rockdyn/ledger: the energy (J) dissipated since the start, over all ranks: [1] Coulomb slip of
// the bonds (intact plastic, broken in shear), [2] Coulomb slip of the contacts, [3] plastic flow of bonds in
// tension, [4] grout slip (0 for a style the run does not use)
class ComputeLedger : public Compute {
 public:
  ComputeLedger(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
  {
    if (narg != 3) error->all(FLERR, "compute rockdyn/ledger takes no arguments");
    vector_flag = 1;
    size_vector = 4;
    extvector = 1;
    vector = values;
  }
  void init() override
  {
    if (!dynamic_cast<BondCohFrict *>(force->bond) && !dynamic_cast<PairContact *>(force->pair))
      error->all(FLERR, "compute rockdyn/ledger needs bond_style rockdyn/cohfrict or pair_style rockdyn/contact");
  }
  void compute_vector() override
  {
    invoked_vector = update->ntimestep;
    auto bond = dynamic_cast<BondCohFrict *>(force->bond);
    auto pair = dynamic_cast<PairContact *>(force->pair);
    const double mine[4] = {bond ? bond->ledger[BondCohFrict::SLIP] : 0.0, pair ? pair->friction : 0.0,
                            bond ? bond->ledger[BondCohFrict::FLOW] : 0.0, bond ? bond->ledger[BondCohFrict::GROUT] : 0.0};
    MPI_Allreduce(mine, values, 4, MPI_DOUBLE, MPI_SUM, world);
  }

 private:
  double values[4] = {0.0, 0.0, 0.0, 0.0};
};

// rockdyn_write_bonds FILE: one line per bond ever made (present or removed), written by rank 0
class WriteBonds : public Command {
 public:
  WriteBonds(LAMMPS *lmp) : Command(lmp) {}
  void command(int narg, char **arg) override
  {
    if (narg != 1) error->all(FLERR, "rockdyn_write_bonds FILE");
    auto bond = the_bond(lmp, "rockdyn_write_bonds");
    std::vector<double> rows;
    for (const auto &r : bond->removed)
      rows.insert(rows.end(), {r.tag1, r.tag2, r.state, r.time, r.peak, r.plastic, 0.0, 0.0, 0.0});
    tagint *tag = atom->tag;
    for (int i = 0; i < atom->nlocal; i++) {
      for (int m = 0; m < atom->num_bond[i]; m++) {
        const tagint other = atom->bond_atom[i][m];
        if (other < tag[i] || atom->bond_type[i][m] <= 0) continue;    // each present bond once: by its lower id
        const double *h = bond->history(i, other);
        const bool shear = h && h[H_STATE] == SHEAR;
        double peak = 0.0, plastic = 0.0, fn = 0.0, fs = 0.0, work = 0.0;
        if (h && bond->ndata >= NDATA) {    // the support's records (zeros without them)
          peak = h[H_PEAK], fn = h[H_FN];
          if (bond->is_grout(atom->bond_type[i][m]))
            work = h[H_WORK];
          else
            plastic = h[H_D0] - h[H_D0FIRST], fs = std::sqrt(h[H_FS] * h[H_FS] + h[H_FS + 1] * h[H_FS + 1] + h[H_FS + 2] * h[H_FS + 2]);
        }
        rows.insert(rows.end(), {(double) tag[i], (double) other, shear ? 2.0 : 0.0, shear ? h[H_TIME] : -1.0, peak,
                                 plastic, fn, fs, work});
      }
    }
    int mine = (int) rows.size(), nprocs = comm->nprocs;
    std::vector<int> counts(nprocs), offsets(nprocs, 0);
    MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
    int total = 0;
    if (comm->me == 0)
      for (int p = 0; p < nprocs; p++) offsets[p] = total, total += counts[p];
    std::vector<double> all(comm->me == 0 ? std::max(total, 1) : 1);
    MPI_Gatherv(rows.data(), mine, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, world);
    if (comm->me != 0) return;
    FILE *fp = fopen(arg[0], "w");
    if (!fp) error->one(FLERR, "rockdyn_write_bonds: cannot open {}", arg[0]);
    fprintf(fp, "# tag1 tag2 state time peak plastic fn fs work  (state 0 intact, 1 broken in tension, 2 in shear; "
                "time of the break, s; largest tension, N; plastic elongation, m; normal force, compression "
                "positive, and shear force, N; grout: |F| as fn, its slip's work, J)\n");
    for (int k = 0; k + 8 < total; k += 9)
      fprintf(fp, "%.0f %.0f %.0f %.17g %.17g %.17g %.17g %.17g %.17g\n", all[k], all[k + 1], all[k + 2], all[k + 3],
              all[k + 4], all[k + 5], all[k + 6], all[k + 7], all[k + 8]);
    fclose(fp);
  }
};

// An equal-style variable's value as a formula that names it (v_name) reads it: printed with %.15g and read
// back (variable.cpp, Variable::retrieve and the v_name branch of Variable::evaluate), i.e. to 15 digits.
double as_referenced(double value)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.15g", value);
  return std::atof(text);
}

// A per-particle double property (fix property/atom d_name) by name; its vector is looked up again each step:
// atom->dvector[index] moves when the per-atom arrays grow (atom.h: find_custom returns the index, flag 1 for
// doubles and cols 0 for a vector).
int custom_vector(LAMMPS *lmp, const char *who, const std::string &name)
{
  int flag = -1, cols = -1;
  const int index = lmp->atom->find_custom(name.c_str(), flag, cols);
  if (index < 0 || flag != 1 || cols != 0)
    lmp->error->all(FLERR, "{}: needs the per-particle value d_{} (fix property/atom d_{})", who, name, name);
  return index;
}

// fix ID group rockdyn/freefield [wave ...]: the force fix addforce adds from the atom-style variables of
// rockdyn's free-field boundary (rockdyn.engines.lammps.drift), computed on the group's particles only (LAMMPS
// evaluates an atom-style variable on every local atom, and a nested v_name once per reference: fix_addforce.cpp,
// variable.cpp).  Every value is computed with the operations of those formulas in their order (the variable
// parser evaluates a binary operator's operands left to right, * and / before + and -, each in double
// precision, and a comparison as 1.0 or 0.0), so the force is the same to the last bit; fz += 0.0 as addforce's
// third value 0.0.  Applied in post_force (and setup), as fix addforce.
class FixFreeField : public Fix {
 public:
  FixFreeField(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    spring = narg > 3 && std::strcmp(arg[narg - 1], "spring") == 0;
    if (spring) narg--;    // the far-field springs' keyword, last
    if (narg != 3 && narg != 18 && !(narg == 24 && std::strcmp(arg[18], "column") == 0))
      error->all(FLERR, "fix rockdyn/freefield: no arguments, or t0 kx ky polx poly speed origin ppv frequency "
                        "cycles zcT A00 A01 A10 A11 [column spacing length rho alpha probe], then [spring]");
    wave = narg >= 18;
    if (wave) {
      std::string a = arg[3];
      if (a.rfind("v_", 0) == 0)
        t0_name = a.substr(2);
      else
        t0 = utils::numeric(FLERR, a, false, lmp);
      double *dst[] = {&kx, &ky, &polx, &poly, &speed, &origin, &ppv, &frequency, &cycles, &zcT,
                       &A[0], &A[1], &A[2], &A[3]};
      for (int k = 0; k < 14; k++) *dst[k] = utils::numeric(FLERR, arg[4 + k], false, lmp);
      if (speed <= 0.0 || frequency <= 0.0 || cycles < 0.0)
        error->all(FLERR, "fix rockdyn/freefield: speed > 0, frequency > 0, cycles >= 0");
      // the window's end as drift.py wrote it: 1/f or cycles/f, rounded once
      end = cycles == 0.0 ? 1.0 / frequency : cycles / frequency;
    }
    if (narg == 24) {
      const double spacing = utils::numeric(FLERR, arg[19], false, lmp), length = utils::numeric(FLERR, arg[20], false, lmp);
      rho = utils::numeric(FLERR, arg[21], false, lmp);
      alpha = utils::numeric(FLERR, arg[22], false, lmp);
      probe = utils::numeric(FLERR, arg[23], false, lmp);
      if (spacing <= 0.0 || length <= 0.0 || rho <= 0.0 || alpha < 0.0 || alpha >= 1.0)
        error->all(FLERR, "fix rockdyn/freefield column: spacing, length, rho > 0, 0 <= alpha < 1");
      column = true;
      cn = std::max(2, (int) std::ceil(length / spacing));
      ch = length / cn;
      cm.assign(cn + 1, rho * ch);
      cm[0] /= 2.0;
      cm[cn] /= 2.0;
      cu.assign(cn + 1, 0.0);
      cv.assign(cn + 1, 0.0);
      cf.assign(cn + 1, 0.0);
      scalar_flag = 1;
      extscalar = 0;
    }
    vector_flag = 1;    // [1]: the boundary's work on the rock so far (J)
    size_vector = 1;
    extvector = 1;
    global_freq = 1;
  }
  int setmask() override { return FixConst::POST_FORCE | FixConst::END_OF_STEP; }
  void init() override
  {
    for (int k = 0; k < NPROP; k++) prop[k] = custom_vector(lmp, "fix rockdyn/freefield", NAMES[k]);
    if (spring)
      for (int k = 0; k < NSPRING; k++) sprop[k] = custom_vector(lmp, "fix rockdyn/freefield spring", SPRING_NAMES[k]);
    if (!t0_name.empty()) {    // an equal-style variable (variable t0 equal $(time)): read at each run's start
      const int ivar = input->variable->find(t0_name.c_str());
      if (ivar < 0 || !input->variable->equalstyle(ivar))
        error->all(FLERR, "fix rockdyn/freefield: {} is not an equal-style variable", t0_name);
      t0 = as_referenced(input->variable->compute_equal(ivar));
    }
  }
  // the spring particles' positions at the fix's first setup (the dynamic stage's start) into d_xs d_ys, which
  // travel with the particles between ranks; later runs' setups keep them
  void setup(int vflag) override
  {
    if (spring && !started) {
      double **x = atom->x, *const *d = atom->dvector;
      for (int i = 0; i < atom->nlocal; i++)
        if (atom->mask[i] & groupbit) {
          d[sprop[3]][i] = x[i][0];
          d[sprop[4]][i] = x[i][1];
        }
      started = true;
    }
    post_force(vflag);
  }
  double compute_scalar() override
  {
    double vff, sff;
    at(probe, vff, sff);
    return vff;
  }
  double compute_vector(int) override
  {
    double all = 0.0;
    MPI_Allreduce(&work, &all, 1, MPI_DOUBLE, MPI_SUM, world);
    return all;
  }
  // the work of this step's force over the step it drives: F . (x(n+1) - x(n)) = dt F . (v + dt f / 2 m), with
  // f the particle's whole force (velocity Verlet's half kick next step); the run's first step from its setup
  // force is left out (the dynamic stage starts at rest)
  void end_of_step() override
  {
    double **f = atom->f, **v = atom->v;
    const double *m = atom->rmass;
    const double dt = update->dt;
    for (size_t k = 0; k < applied_ids.size(); k++) {
      const int i = applied_ids[k];
      const double vx = v[i][0] + 0.5 * dt * f[i][0] / m[i], vy = v[i][1] + 0.5 * dt * f[i][1] / m[i];
      work += dt * (applied[2 * k] * vx + applied[2 * k + 1] * vy);
    }
  }
  void post_force(int) override
  {
    applied.clear();
    applied_ids.clear();
    double **f = atom->f, **v = atom->v;
    const int *mask = atom->mask;
    const int nlocal = atom->nlocal;
    double *const *d = atom->dvector;
    const double *fsx = d[prop[0]], *fsy = d[prop[1]], *lnx = d[prop[2]], *lny = d[prop[3]], *cxx = d[prop[4]],
                 *cxy = d[prop[5]], *cyy = d[prop[6]], *x0 = d[prop[7]], *y0 = d[prop[8]];
    // the time (s): the thermo keyword `time` (thermo.cpp, compute_time) when the fix first ran, then counted in
    // steps from there; `time` itself is summed anew at each `run` (update->atime), so its last digits, and the
    // wave after them, would depend on how the run is cut into pieces (frames)
    if (base_step < 0) {
      base_step = update->ntimestep;
      base_time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
    }
    const double now = base_time + (update->ntimestep - base_step) * update->dt;
    if (column && update->ntimestep != stepped) {    // once a step (a run's setup calls this again at its step)
      step_column(pulse(now - t0), update->dt);
      stepped = update->ntimestep;
    }
    const double T = column ? zcT / (rho * speed) : 0.0;
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      double fx, fy, uff = 0.0;    // uff: the free field's displacement along pol (m), for the springs
      if (!wave) {    // d_fsx-d_cxx*vx-d_cxy*vy, d_fsy-d_cxy*vx-d_cyy*vy
        fx = fsx[i] - cxx[i] * v[i][0] - cxy[i] * v[i][1];
        fy = fsy[i] - cxy[i] * v[i][0] - cyy[i] * v[i][1];
      } else if (column) {
        double vff, sff;
        at((x0[i] * kx + y0[i] * ky) - origin, vff, sff, spring ? &uff : nullptr);
        const double rx = vff * polx - v[i][0], ry = vff * poly - v[i][1];
        fx = fsx[i] - T * sff * (A[0] * lnx[i] + A[1] * lny[i]) + cxx[i] * rx + cxy[i] * ry;
        fy = fsy[i] - T * sff * (A[2] * lnx[i] + A[3] * lny[i]) + cxy[i] * rx + cyy[i] * ry;
      } else {
        const double tau = now - t0 - ((x0[i] * kx + y0[i] * ky) - origin) / speed;
        const double vin = pulse(tau);
        if (spring) uff = pulse_displacement(tau);
        const double rx = vin * polx - v[i][0], ry = vin * poly - v[i][1];
        fx = fsx[i] - zcT * vin * (A[0] * lnx[i] + A[1] * lny[i]) + cxx[i] * rx + cxy[i] * ry;
        fy = fsy[i] - zcT * vin * (A[2] * lnx[i] + A[3] * lny[i]) + cxy[i] * rx + cyy[i] * ry;
      }
      if (spring) {    // - K (x - xs - pol u_ff): the far field's springs on the displacement relative to the free field
        const double *kxx = d[sprop[0]], *kxy = d[sprop[1]], *kyy = d[sprop[2]], *xs = d[sprop[3]], *ys = d[sprop[4]];
        const double dx = atom->x[i][0] - xs[i] - polx * uff, dy = atom->x[i][1] - ys[i] - poly * uff;
        fx -= kxx[i] * dx + kxy[i] * dy;
        fy -= kxy[i] * dx + kyy[i] * dy;
      }
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += 0.0;
      applied_ids.push_back(i);
      applied.push_back(fx);
      applied.push_back(fy);
    }
  }

 private:
  enum { NPROP = 9 };
  const char *NAMES[NPROP] = {"fsx", "fsy", "lnx", "lny", "cxx", "cxy", "cyy", "x0", "y0"};
  int prop[NPROP] = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  enum { NSPRING = 5 };
  const char *SPRING_NAMES[NSPRING] = {"kxx", "kxy", "kyy", "xs", "ys"};
  int sprop[NSPRING] = {-1, -1, -1, -1, -1};
  bool spring = false, started = false;    // far-field springs; their start positions taken
  bool wave = false;
  std::string t0_name;
  double t0 = 0.0, kx = 0.0, ky = 0.0, polx = 0.0, poly = 0.0, speed = 1.0, origin = 0.0, ppv = 0.0,
         frequency = 1.0, cycles = 0.0, zcT = 0.0, end = 0.0;
  double A[4] = {0.0, 0.0, 0.0, 0.0};
  // the damped free field's column: cn elements of ch (m), node masses cm (kg/m2), displacements cu, velocities cv
  bool column = false;
  int cn = 0;
  double ch = 1.0, rho = 1.0, alpha = 0.0, probe = 0.0;
  std::vector<double> cm, cu, cv, cf;    // cf: the nodes' forces of a step (kept, not allocated each step)
  bigint base_step = -1;           // the step and time (s) `now` counts from
  double base_time = 0.0;
  std::vector<int> applied_ids;    // this step's forces on the group's owned particles (N), for the work
  std::vector<double> applied;
  double work = 0.0;               // J, this rank's share
  bigint stepped = -1;

  // the column one step on (drift2d.py's Column.step): spring forces, the base's input and the top's dashpot,
  // YADE's local damping f (1 - alpha sign(f (v + dt f / 2 m))), then v and u
  void step_column(double vin, double dt)
  {
    const double k = rho * speed * speed / ch, z = rho * speed;
    std::fill(cf.begin(), cf.end(), 0.0);
    for (int e = 0; e < cn; e++) {
      const double tension = k * (cu[e + 1] - cu[e]);
      cf[e] += tension;
      cf[e + 1] -= tension;
    }
    cf[0] += 2.0 * z * vin - z * cv[0];
    cf[cn] -= z * cv[cn];
    for (int j = 0; j <= cn; j++) {
      const double g = cf[j] * (cv[j] + 0.5 * dt * cf[j] / cm[j]);
      const double sign = g > 0.0 ? 1.0 : (g < 0.0 ? -1.0 : 0.0);
      cf[j] *= 1.0 - alpha * sign;
      cv[j] += cf[j] / cm[j] * dt;
      cu[j] += cv[j] * dt;
    }
  }

  // the column's velocity (m/s) and stress (Pa, compression positive) at place s (m from its base), linear
  // between nodes (drift2d.py's Column.place and at), and, given uff, its displacement (m) there (Column.displacement)
  void at(double s, double &vff, double &sff, double *uff = nullptr) const
  {
    const double x = std::min(std::max(s / ch, 0.0), cn - 1e-9);
    const int j = (int) x, e = std::min(j, cn - 1);
    const double w = x - j;
    vff = (1.0 - w) * cv[j] + w * cv[j + 1];
    sff = -rho * speed * speed * (cu[e + 1] - cu[e]) / ch;
    if (uff) *uff = (1.0 - w) * cu[j] + w * cu[j + 1];
  }

  // the incident particle displacement (m) at delay tau (s), pulse()'s integral (drift2d.py's
  // incident_displacement): Eq. 10's pulse leaves 0.5 PPV / f, whole sine cycles nothing
  double pulse_displacement(double tau) const
  {
    const double w = 2.0 * PI * frequency;
    tau = std::min(std::max(tau, 0.0), (cycles == 0.0 ? 1.0 : cycles) / frequency);
    if (cycles == 0.0) return 0.5 * ppv * (tau - std::sin(w * tau) / w);
    return ppv * (1.0 - std::cos(w * tau)) / w;
  }

  // the incident particle velocity (m/s) at delay tau (s); the window's bounds multiply as 1.0 or 0.0, as the
  // formula's (v_tau>=0)*(v_tau<=end) do (a zero keeps the sign the product gives it)
  double pulse(double tau) const
  {
    const double in = tau >= 0.0 ? 1.0 : 0.0, before_end = tau <= end ? 1.0 : 0.0;
    if (cycles == 0.0) return 0.5 * ppv * (1.0 - std::cos(2.0 * PI * frequency * tau)) * in * before_end;
    return ppv * std::sin(2.0 * PI * frequency * tau) * in * before_end;
  }
};

// fix ID group rockdyn/ramp up|down start steps fx fy tz: the ramped static forces of the drift's static stages
// (in-situ: fix addforce of v_ramp*d_fsx; excavation: of v_left*(f_before[1]-f_after[1]) and a torque fix of
// v_left*(f_before[3]-f_after[3])), on the group only and computed as those formulas are (factor first, then times the value);
// fz += 0.0 as addforce's third value.  The equal-style ramp ternary(step-start<steps,(step-start)/steps,1.0)
// reads the thermo keyword `step` as a double (thermo.cpp: bigint -> double).
class FixRamp : public Fix {
 public:
  FixRamp(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    if (narg != 9) error->all(FLERR, "fix rockdyn/ramp: up|down start steps fx fy tz");
    if (std::strcmp(arg[3], "up") == 0)
      up = true;
    else if (std::strcmp(arg[3], "down") != 0)
      error->all(FLERR, "fix rockdyn/ramp: up or down, not {}", arg[3]);
    start = utils::numeric(FLERR, arg[4], false, lmp);
    steps = utils::numeric(FLERR, arg[5], false, lmp);
    for (int k = 0; k < 3; k++) {
      const std::string a = arg[6 + k];
      if (a == "NULL") continue;
      if (a.rfind("d_", 0) == 0) {
        value[k].name = a.substr(2);
        continue;
      }
      const auto minus = a.find("-f_");
      if (a.rfind("f_", 0) != 0 || minus == std::string::npos)
        error->all(FLERR, "fix rockdyn/ramp: {} is not d_name, f_A[k]-f_B[k] or NULL", a);
      parse_column(a.substr(0, minus), value[k].fix[0], value[k].col[0]);
      parse_column(a.substr(minus + 1), value[k].fix[1], value[k].col[1]);
    }
  }
  int setmask() override { return FixConst::POST_FORCE; }
  void init() override
  {
    if (!value[2].empty() && !atom->torque_flag) error->all(FLERR, "fix rockdyn/ramp: tz needs particles with torque");
    for (auto &val : value) {
      if (!val.name.empty()) val.index = custom_vector(lmp, "fix rockdyn/ramp", val.name);
      for (int j = 0; j < 2 && !val.fix[0].empty(); j++) {
        Fix *fix = modify->get_fix_by_id(val.fix[j]);
        if (!fix || !fix->peratom_flag || fix->size_peratom_cols < val.col[j])
          error->all(FLERR, "fix rockdyn/ramp: f_{}[{}] is not a per-atom array's column", val.fix[j], val.col[j]);
        val.source[j] = fix;
      }
    }
  }
  void setup(int vflag) override { post_force(vflag); }
  void post_force(int) override
  {
    const double s = (double) update->ntimestep - start;
    // the factor was an equal-style variable (v_ramp, v_left) in the force's formula: 15 digits of it
    const double factor = as_referenced(up ? (s < steps ? s / steps : 1.0) : (s < steps ? 1.0 - s / steps : 0.0));
    const int *mask = atom->mask;
    const int nlocal = atom->nlocal;
    double **f = atom->f, **torque = atom->torque;
    for (int k = 0; k < 3; k++) {
      if (value[k].empty()) continue;
      const Value &val = value[k];
      const double *d = val.index >= 0 ? atom->dvector[val.index] : nullptr;
      double **a = d ? nullptr : val.source[0]->array_atom, **b = d ? nullptr : val.source[1]->array_atom;
      const int ca = val.col[0] - 1, cb = val.col[1] - 1;
      for (int i = 0; i < nlocal; i++) {
        if (!(mask[i] & groupbit)) continue;
        const double add = factor * (d ? d[i] : a[i][ca] - b[i][cb]);
        if (k < 2)
          f[i][k] += add;
        else
          torque[i][2] += add;
      }
    }
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & groupbit) f[i][2] += 0.0;
  }

 private:
  struct Value {
    std::string name, fix[2];
    int index = -1, col[2] = {0, 0};
    Fix *source[2] = {nullptr, nullptr};
    bool empty() const { return name.empty() && fix[0].empty(); }
  };
  bool up = false;
  double start = 0.0, steps = 1.0;
  Value value[3];

  void parse_column(const std::string &a, std::string &fix, int &col)    // f_ID[k] -> ID, k (from 1)
  {
    const auto open = a.find('['), close = a.find(']');
    if (a.rfind("f_", 0) != 0 || open == std::string::npos || close != a.size() - 1)
      error->all(FLERR, "fix rockdyn/ramp: {} is not f_ID[k]", a);
    fix = a.substr(2, open - 2);
    col = utils::inumeric(FLERR, a.substr(open + 1, close - open - 1), false, lmp);
    if (col < 1) error->all(FLERR, "fix rockdyn/ramp: {}: columns count from 1", a);
  }
};

Fix *make_freefield(LAMMPS *lmp, int narg, char **arg) { return new FixFreeField(lmp, narg, arg); }
Fix *make_ramp(LAMMPS *lmp, int narg, char **arg) { return new FixRamp(lmp, narg, arg); }
Bond *make_bond(LAMMPS *lmp) { return new BondCohFrict(lmp); }
Compute *make_breaks(LAMMPS *lmp, int narg, char **arg) { return new ComputeBreaks(lmp, narg, arg); }
Compute *make_ledger(LAMMPS *lmp, int narg, char **arg) { return new ComputeLedger(lmp, narg, arg); }
Pair *make_contact(LAMMPS *lmp) { return new PairContact(lmp); }
Command *make_write_bonds(LAMMPS *lmp) { return new WriteBonds(lmp); }

// LAMMPS's plugin record (its documented layout: version, style, name, info, author, creator, handle)
typedef void *(*creator1)(LAMMPS *);
typedef void *(*creator2)(LAMMPS *, int, char **);
struct PluginRecord {
  const char *version, *style, *name, *info, *author;
  union {
    creator1 v1;
    creator2 v2;
  } creator;
  void *handle;
};
typedef void (*register_fn)(PluginRecord *, void *);

}    // namespace

extern "C" void lammpsplugin_init(void *ptr, void *handle, void *regfunc)
{
  auto lmp = static_cast<LAMMPS *>(ptr);
  if (std::strcmp(lmp->version, ROCKDYN_LAMMPS_VERSION) != 0)
    lmp->error->all(FLERR, "rockdyn's LAMMPS plugin was built for LAMMPS '{}' and refuses LAMMPS '{}': rebuild it "
                           "with `python -m rockdyn.engines.lammps.plugin` (make setup)",
                    ROCKDYN_LAMMPS_VERSION, lmp->version);
  auto reg = (register_fn) regfunc;
  // styles made by (LAMMPS *) take creator v1, those made by (LAMMPS *, narg, arg) v2
  auto add = [&](const char *style, const char *name, const char *info, creator1 v1, creator2 v2) {
    PluginRecord record = {ROCKDYN_LAMMPS_VERSION, style, name, info, "rockdyn", {nullptr}, handle};
    if (v1)
      record.creator.v1 = v1;
    else
      record.creator.v2 = v2;
    reg(&record, lmp);
  };
  add("bond", "rockdyn/cohfrict", "YADE's CohFrictPhys bond (tension cut-off, Mohr-Coulomb shear, frictional after breaking)",
      (creator1) &make_bond, nullptr);
  add("compute", "rockdyn/breaks", "bonds broken by mode", nullptr, (creator2) &make_breaks);
  add("compute", "rockdyn/ledger", "energy dissipated by slip, plastic flow and grout", nullptr, (creator2) &make_ledger);
  add("pair", "rockdyn/contact", "YADE's frictional contact of the bond material", (creator1) &make_contact, nullptr);
  add("command", "rockdyn_write_bonds", "every bond's state", (creator1) &make_write_bonds, nullptr);
  add("fix", "rockdyn/freefield", "the free-field boundary's force", nullptr, (creator2) &make_freefield);
  add("fix", "rockdyn/ramp", "ramped static forces and torques", nullptr, (creator2) &make_ramp);
}
