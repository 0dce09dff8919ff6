// Export of a scene to LAMMPS (20220106, GRANULAR package): input deck and data file.
//
// Homogeneous shear: the data file holds the particles of granular-sim's own random insertion
// (same seed, same diameters and positions) in the enlarged cell; the deck compresses the
// triclinic box to cell.size while shearing (fix deform, edges linear in time), removes the net
// momentum relative to the streaming profile, shears at fixed volume (prepare) and samples the
// measuring window. Concave flow: the data file holds the last frame of the trajectory named by
// initial.from (homogeneous shear: the walls cut by height; a concave run, granular-sim's or an
// imported LAMMPS one: its own walls, as granular-sim continues it), with the wall particles as
// atom types 2 (bottom, -V) and 3 (top, +V); z is a fixed boundary; the walls move with fix move linear, the flowing
// particles (type 1) feel fix addforce m g sign(z - z0) and are the only ones integrated.
#include "granular_lammps/export.hpp"

#include "granular_trajectory/disk.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <system_error>
#include <vector>

#include "granular_sim/concave.hpp"
#include "granular_trajectory/h5md.hpp"
#include "granular_lammps/params.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/initial_state.hpp"
#include "granular_sim/run.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

#ifndef GRANULAR_VERSION
#define GRANULAR_VERSION "unknown"
#endif

namespace granular_lammps {

// The engine's scene, packing and state types, which the export reads.
using namespace granular;

namespace {

struct State {
  std::vector<double> diameter, x, v, w;
  std::vector<int> type;  // 1 flowing, 2 bottom wall, 3 top wall
  std::array<double, 3> box{};
};

State inserted_state(const Scene& scene) {
  System s;
  s.cell.shear_rate = scene.shear_rate;
  insert_random(s, {scene.cell_size, scene.phi, scene.phi_insert, scene.diameter_range,
                    static_cast<std::uint64_t>(scene.seed)});
  State st;
  st.box = s.cell.L;
  st.x = s.p.x;
  st.v.assign(3 * s.p.n, 0.0);
  st.w.assign(3 * s.p.n, 0.0);
  for (std::size_t i = 0; i < s.p.n; ++i) {
    st.diameter.push_back(2.0 * s.p.radius[i]);
    st.type.push_back(1);
    st.v[3 * i] = scene.shear_rate * s.p.x[3 * i + 2];  // LAMMPS streams at gdot (z - zlo)
  }
  return st;
}

State initial_from_state(const Scene& scene) {
  State st;
  std::vector<std::int64_t> species;  // from a concave trajectory (a continuation): its walls
  read_initial_from(scene, [&](const h5md::Reader& f, const InitialFromError& bad) {
    const bool continuation = initial_flow(f, scene, bad) == Flow::concave;
    StoredFrame last = read_last_frame(f, scene);
    // A concave state keeps its walls, as granular-sim continues it (load_initial_state).
    if (continuation) species = continued_species(f, last.diameter.size(), last.copies, bad);
    st.diameter = std::move(last.diameter);
    st.x = std::move(last.x);
    st.v = std::move(last.v);
    st.w = std::move(last.w);
  });
  st.box = scene.cell_size;
  wrap_into_cell(st.x, st.box);
  const double V = scene.wall_velocity();
  for (std::size_t i = 0; i < st.diameter.size(); ++i) {
    // LAMMPS atom types 1, 2, 3: the species (flowing, bottom, top wall) plus one; from a
    // homogeneous state by height, from a concave one as it was.
    const std::int64_t sp = species.empty() ? species_at_height(st.x[3 * i + 2], scene) : species[i];
    const int type = static_cast<int>(sp) + 1;
    st.type.push_back(type);
    if (type != 1) {
      st.v[3 * i] = type == 2 ? -V : V;
      st.v[3 * i + 1] = st.v[3 * i + 2] = 0.0;
      for (int d = 0; d < 3; ++d) st.w[3 * i + d] = 0.0;
    }
  }
  return st;
}

std::string data_file(const Scene& scene, const State& st, bool concave) {
  std::string s = fmt::format("LAMMPS data file: {} (granular-sim export-lammps {}, seed {})\n\n",
                              scene.file, GRANULAR_VERSION, scene.seed);
  const std::size_t n = st.diameter.size();
  s += fmt::format("{} atoms\n{} atom types\n\n", n, concave ? 3 : 1);
  s += fmt::format("0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n0 {:.17g} zlo zhi\n", st.box[0], st.box[1], st.box[2]);
  if (!concave) s += "0 0 0 xy xz yz\n";
  const double density = 6.0 / std::numbers::pi;  // mass of a sphere = d^3
  s += "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < n; ++i)
    s += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 0 0 0\n", i + 1, st.type[i], st.diameter[i],
                     density, st.x[3 * i], st.x[3 * i + 1], st.x[3 * i + 2]);
  s += "\nVelocities\n\n";
  for (std::size_t i = 0; i < n; ++i)
    s += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, st.v[3 * i], st.v[3 * i + 1],
                     st.v[3 * i + 2], st.w[3 * i], st.w[3 * i + 1], st.w[3 * i + 2]);
  return s;
}

// Written under a temporary name, checked, flushed to the disk and renamed: a deck is either
// complete or absent (WriteError on a full disk, the temporary file removed).
void write_file(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = std::filesystem::path(path.string() + ".writing");
  const std::string what = path.filename().string();
  try {
    require_space(tmp, text.size(), what);
    {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      out.close();
      if (!out) throw WriteError(tmp, what, "the write failed (is the disk full?)");
    }
    commit_file(tmp, path, what);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}


// The numbers a deck needs: contact constants, the timestep, and granular-sim's schedule in
// steps (a concave scene is exported from initial.from: no compression).
struct DeckNumbers {
  double gamma_n = 0.0, gamma_t = 0.0, t_c = 0.0, dt = 0.0, gdot = 0.0, V = 0.0, z0 = 0.0;
  std::int64_t ns = 0, ncomp = 0, nprep_sim = 0, nprep = 0, nmeas = 0;
  long long layers = 0;
};

DeckNumbers deck_numbers(const Scene& scene) {
  DeckNumbers k;
  const ContactParams c =
      make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
  k.gamma_n = c.gamma_n_reference;
  k.gamma_t = c.gamma_t_over_gamma_n * k.gamma_n;
  k.t_c = contact_time(scene.k_n, reference_m_eff, k.gamma_n);
  k.dt = scene_timestep(scene);
  k.gdot = scene.shear_rate;
  const Schedule sched = make_schedule(scene, k.dt);
  k.ns = sched.sample;
  k.ncomp = sched.compress;
  k.nprep_sim = sched.prepare;
  k.nmeas = sched.measure;
  // Averaging fixes report on multiples of ns: the preparation is rounded up to one (>= ns).
  k.nprep = std::max<std::int64_t>(k.ns, (k.nprep_sim + k.ns - 1) / k.ns * k.ns);
  k.V = scene.wall_velocity();
  k.z0 = 0.5 * scene.cell_size[2];
  k.layers = static_cast<long long>(layer_count(scene));
  return k;
}

// The deck text, a line at a time.
struct DeckText {
  std::string text;
  void line(const std::string& l) { text += l + "\n"; }
};

// Comment header: provenance, how to run and import, the derived numbers, the resolved scene.
void write_header(DeckText& d, const Scene& scene, const DeckNumbers& k, bool concave) {
  d.line(fmt::format("# LAMMPS input deck written by granular-sim export-lammps (granular-diffusion {})", GRANULAR_VERSION));
  d.line(fmt::format("# scene: {}", scene.file));
  d.line(fmt::format("# seed: {}", scene.seed));
  d.line("# Run in this folder: lmp -in in.lammps   or   mpirun -np K lmp -in in.lammps");
  d.line("# Then: granular-analysis import-lammps dump.meas.lammpstrj --stress stress.txt --deck in.lammps"
         + std::string(concave ? " --layer-stress layer_stress.txt" : "") + " --out .");
  d.line("# Outputs: dump.meas.lammpstrj (a frame every run.sample_every strain of the measuring window,");
  d.line("# its first step included), stress.txt (interval-averaged pressure tensors; its first line");
  d.line("# '#granular-lammps-params;...' holds the run parameters for the importer)" +
         std::string(concave ? ", layer_stress.txt (contact stress per layer, summed per-atom virials)." : "."));
  d.line(fmt::format("# Derived: gamma_n = {:.12g} (d-d pair, e_n = {:g}), t_c = {:.12g}, dt = t_c*{:g} = {:.12g};",
                     k.gamma_n, scene.restitution, k.t_c, scene.dt_over_tc, k.dt));
  d.line(fmt::format("# steps: compress {} prepare {} (granular-sim: {}) measure {} sample every {}", k.ncomp, k.nprep,
                     k.nprep_sim, k.nmeas, k.ns));
  d.line("# The scene after --set overrides:");
  std::size_t a = 0;
  const std::string& t = scene.resolved_toml;
  while (a < t.size()) {
    std::size_t b = t.find('\n', a);
    if (b == std::string::npos) b = t.size();
    d.line("#scene| " + t.substr(a, b - a));
    a = b + 1;
  }
  d.line("");
}

// Units, atoms, boundaries, the contact law and the timestep.
void write_setup(DeckText& d, const Scene& scene, const DeckNumbers& k, bool concave) {
  d.line("units           lj");
  d.line("atom_style      sphere");
  d.line("atom_modify     map array");
  d.line("dimension       3");
  d.line(concave ? "boundary        p p f" : "boundary        p p p");
  d.line("comm_modify     vel yes");
  d.line("read_data       data.lammps");
  d.line("");
  d.line(fmt::format("pair_style      gran/hooke/history {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1", scene.k_n,
                     scene.kt_over_kn * scene.k_n, k.gamma_n, k.gamma_t, scene.friction));
  d.line("pair_coeff      * *");
  d.line(fmt::format("neighbor        {:.17g} bin", scene.skin));
  d.line("neigh_modify    delay 0 every 1 check yes");
  d.line(fmt::format("timestep        {:.17g}", k.dt));
}

// The run parameters for the importer (lammps/include/granular_lammps/params.hpp).
std::string params_line(const Scene& scene, const DeckNumbers& k, std::size_t n, bool concave) {
  const auto& L = scene.cell_size;
  const auto real = [](double v) { return fmt::format("{:.17g}", v); };
  const auto whole = [](auto v) { return fmt::format("{}", v); };
  std::vector<std::pair<std::string, std::string>> items = {
      {"flow", std::string(flow_name(scene.flow))},         {"N", whole(n)},            {"Lx", real(L[0])},
      {"Ly", real(L[1])},           {"Lz", real(L[2])},         {"seed", whole(scene.seed)},
      {"gdot", real(k.gdot)},       {"dt", real(k.dt)},         {"nsample", whole(k.ns)},
      {"ncompress", whole(k.ncomp)}, {"nprepare", whole(k.nprep)}, {"nmeasure", whole(k.nmeas)},
      {"kn", real(scene.k_n)},      {"kt", real(scene.kt_over_kn * scene.k_n)}, {"gamman", real(k.gamma_n)},
      {"gammat", real(k.gamma_t)},  {"xmu", real(scene.friction)}, {"skin", real(scene.skin)},
      {"en", real(scene.restitution)}};
  if (concave)
    items.insert(items.end(), {{"g", real(scene.g)},
                               {"wall_velocity", real(k.V)},
                               {"wall_thickness", real(scene.wall_thickness)},
                               {"flow_height", real(scene.flow_height())},
                               {"layer_thickness", real(scene.layer_thickness)},
                               {"layers", whole(k.layers)}});
  return granular_lammps::format_params(items);
}

// Homogeneous shear: compression while shearing, momentum removal, shear at fixed volume.
void write_homogeneous_protocol(DeckText& d, const Scene& scene, const DeckNumbers& k) {
  const auto& L = scene.cell_size;
  d.line("fix             integ all nve/sphere");
  d.line("compute         tdef all temp/deform");
  d.line("compute         pc all pressure NULL virial");
  d.line("compute         pk all pressure tdef ke");
  d.line("thermo_style    custom step c_tdef c_pc c_pk c_pc[5] c_pk[5] xz vol");
  d.line("thermo_modify   lost error norm no flush yes");
  d.line(fmt::format("thermo          {}", 10 * k.ns));
  d.line("");
  d.line("# ---- compression to cell.size while shearing (edges linear in time, affine positions)");
  d.line("print           \"granular: compression run\"");
  d.line(fmt::format("fix             def all deform 1 x final 0 {0:.17g} y final 0 {1:.17g} z final 0 {2:.17g} xz erate "
                     "{3:.17g} remap v flip yes units box", L[0], L[1], L[2], k.gdot));
  d.line(fmt::format("run             {}", k.ncomp));
  d.line("unfix           def");
  d.line("");
  d.line("# Net momentum removed relative to the streaming profile gdot (z - zlo).");
  d.line("variable        mz atom mass*(z-zlo)");
  d.line("compute         mzsum all reduce sum v_mz");
  d.line("thermo_style    custom step c_mzsum");
  d.line("run             0 post no");
  d.line(fmt::format("variable        vshift equal $({:.17g}*c_mzsum/mass(all))", k.gdot));
  d.line("velocity        all zero linear");
  d.line("velocity        all set ${vshift} 0.0 0.0 sum yes units box");
  d.line("uncompute       mzsum");
  d.line("thermo_style    custom step c_tdef c_pc c_pk c_pc[5] c_pk[5] xz vol");
  d.line("thermo_modify   lost error norm no flush yes");
  d.line("");
  d.line("# ---- shear at fixed volume; step 0 = start of the preparation");
  d.line("reset_timestep  0");
  d.line(fmt::format("fix             def all deform 1 xz erate {:.17g} remap v flip yes", k.gdot));
  d.line(fmt::format("variable        vpx atom vx-{:.17g}*(z-zlo)", k.gdot));
}

// Concave flow: walls moving at -V and +V, the body force on the flowing particles, layer bins.
void write_concave_protocol(DeckText& d, const Scene& scene, const DeckNumbers& k) {
  d.line("group           flow type 1");
  d.line("group           wbot type 2");
  d.line("group           wtop type 3");
  d.line("fix             integ flow nve/sphere");
  d.line(fmt::format("fix             mbot wbot move linear {:.17g} 0 0", -k.V));
  d.line(fmt::format("fix             mtop wtop move linear {:.17g} 0 0", k.V));
  d.line(fmt::format("variable        fz atom mass*{:.17g}*(2*(z>{:.17g})-1)", scene.g, k.z0));
  d.line("fix             body flow addforce 0.0 0.0 v_fz");
  d.line("compute         tflow flow temp");
  d.line("compute         pc all pressure NULL virial");
  d.line("compute         pk all pressure tflow ke");
  d.line("thermo_style    custom step c_tflow c_pc c_pk c_pc[5] c_pk[5]");
  d.line("thermo_modify   lost error norm no flush yes");
  d.line(fmt::format("thermo          {}", 10 * k.ns));
  d.line("variable        vpx atom vx");
  d.line(fmt::format("compute         slab all chunk/atom bin/1d z 0.0 {:.17g} units box nchunk once", scene.layer_thickness));
  d.line("compute         sa all stress/atom NULL pair");
}

// Preparation, the averaging fixes (starting one interval before the window), the window.
void write_window(DeckText& d, const DeckNumbers& k, const std::string& params, bool concave) {
  d.line("print           \"granular: preparation run\"");
  d.line(fmt::format("run             {}", k.nprep - k.ns));
  d.line("");
  d.line("# Interval averages start one interval before the measuring window, so that its first frame");
  d.line("# already has the averages of the interval ending there.");
  d.line(fmt::format("fix             vpa all ave/atom 1 {0} {0} v_vpx", k.ns));
  d.line(fmt::format("fix             pav all ave/time 1 {0} {0} c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] &", k.ns));
  d.line("                c_pk[1] c_pk[2] c_pk[3] c_pk[4] c_pk[5] c_pk[6] file stress.txt format \" %.12g\" &");
  d.line(fmt::format("                title1 \"{}\" &", params));
  d.line("                title2 \"# TimeStep pc_xx pc_yy pc_zz pc_xy pc_xz pc_yz pk_xx pk_yy pk_zz pk_xy pk_xz pk_yz\"");
  if (concave)
    d.line(fmt::format("fix             lav all ave/chunk 1 {0} {0} slab c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] "
                       "c_sa[6] norm none file layer_stress.txt format \" %.12g\"", k.ns));
  d.line(fmt::format("run             {}", k.ns));
  d.line("");
  d.line("# ---- measuring window");
  d.line(fmt::format("dump            meas all custom {} dump.meas.lammpstrj id type diameter mass x y z ix iy iz &", k.ns));
  d.line("                vx vy vz omegax omegay omegaz f_vpa");
  d.line("dump_modify     meas sort id format float %.14g");
  d.line(fmt::format("thermo          {}", k.ns));
  d.line("print           \"granular: measuring run\"");
  d.line(fmt::format("run             {}", k.nmeas));
  d.line("print           \"granular: done\"");
}

}  // namespace

LammpsDeck make_lammps_deck(const Scene& scene) {
  const bool concave = scene.flow == Flow::concave;
  if (scene.damping != DampingConvention::lammps)
    throw SceneError(scene.file + ": contact.damping = \"exact\" cannot be exported: LAMMPS gran/hooke/history "
                                  "has one gamma_n for every pair (allowed for export-lammps: \"lammps\")");
  if (concave && scene.initial_from.empty())
    throw SceneError(scene.file + ": initial.from = \"\": export-lammps of a concave scene needs the homogeneous "
                                  "state as a trajectory.h5 (allowed: an existing homogeneous-shear trajectory.h5)");
  const DeckNumbers k = deck_numbers(scene);
  if (!concave && k.ncomp < 1)
    throw SceneError(fmt::format("{}: run.strain_compress = {:g} is shorter than one step (allowed for "
                                 "export-lammps: at least gdot*dt = {:g})", scene.file, scene.strain_compress,
                                 k.gdot * k.dt));

  const State st = concave ? initial_from_state(scene) : inserted_state(scene);
  const std::size_t n = st.diameter.size();
  LammpsDeck out;
  out.particles = static_cast<std::int64_t>(n);
  out.data = data_file(scene, st, concave);

  DeckText d;
  write_header(d, scene, k, concave);
  write_setup(d, scene, k, concave);
  const std::string params = params_line(scene, k, n, concave);
  if (concave)
    write_concave_protocol(d, scene, k);
  else
    write_homogeneous_protocol(d, scene, k);
  write_window(d, k, params, concave);
  out.deck = d.text;
  return out;
}

void write_lammps_deck(const LammpsDeck& deck, const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  write_file(out_dir / "data.lammps", deck.data);
  try {
    write_file(out_dir / "in.lammps", deck.deck);
  } catch (...) {
    // No half deck: the data file goes too.
    std::error_code ec;
    std::filesystem::remove(out_dir / "data.lammps", ec);
    throw;
  }
}

}  // namespace granular_lammps
