// Export of a scene to LAMMPS (20220106, GRANULAR package): input deck and data file.
//
// Homogeneous shear: the data file holds the particles of granular-sim's own random insertion
// (same seed, same diameters and positions) in the enlarged cell; the deck compresses the
// triclinic box to cell.size while shearing (fix deform, edges linear in time), removes the net
// momentum relative to the streaming profile, shears at fixed volume (prepare) and samples the
// measuring window. Concave flow: the data file holds the last frame of the homogeneous
// trajectory named by initial.from, with the wall particles as atom types 2 (bottom, -V) and
// 3 (top, +V); z is a fixed boundary; the walls move with fix move linear, the flowing
// particles (type 1) feel fix addforce m g sign(z - z0) and are the only ones integrated.
#include "granular_lammps/export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <system_error>
#include <vector>

#include "granular/h5md.hpp"
#include "granular_lammps/params.hpp"
#include "granular/packing.hpp"
#include "granular/run.hpp"
#include "granular/system.hpp"
#include "granular/units.hpp"

#ifndef GRANULAR_VERSION
#define GRANULAR_VERSION "unknown"
#endif

namespace granular {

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
  const std::string file = scene.initial_from;
  auto bad = [&](const std::string& what) {
    return SceneError(scene.file + ": initial.from = \"" + file + "\": " + what);
  };
  State st;
  try {
    const h5md::Reader f(file);
    if (f.parameter_int("complete") != 1) throw bad("the run that wrote it is incomplete");
    if (f.parameter_string("flow") != "homogeneous_shear") throw bad("not a homogeneous-shear trajectory");
    const auto edges = f.box();
    for (int d = 0; d < 3; ++d)
      if (std::abs(edges[d] - scene.cell_size[d]) > 1e-9)
        throw bad(fmt::format("its cell [{:g}, {:g}, {:g}] differs from cell.size [{:g}, {:g}, {:g}]", edges[0],
                              edges[1], edges[2], scene.cell_size[0], scene.cell_size[1], scene.cell_size[2]));
    st.diameter = f.diameter();
    const std::size_t frames = f.frames();
    if (frames == 0 || st.diameter.empty()) throw bad("holds no frame or no particle");
    st.x = f.particle_frame("position", frames - 1);
    st.v = f.particle_frame("velocity", frames - 1);
    st.w = f.particle_frame("angular_velocity", frames - 1);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const SceneError*>(&e)) throw;
    throw bad(e.what());
  }
  st.box = scene.cell_size;
  const double V = scene.wall_velocity(), Lz = scene.cell_size[2];
  for (std::size_t i = 0; i < st.diameter.size(); ++i) {
    for (int d = 0; d < 3; ++d) st.x[3 * i + d] -= st.box[d] * std::floor(st.x[3 * i + d] / st.box[d]);
    const double z = st.x[3 * i + 2];
    const int type = z < scene.wall_thickness ? 2 : (z >= Lz - scene.wall_thickness ? 3 : 1);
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

void write_file(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = std::filesystem::path(path.string() + ".writing");
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(fmt::format("{}: cannot be written", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

LammpsDeck make_lammps_deck(const Scene& scene) {
  const bool concave = scene.flow == "concave";
  if (scene.damping != DampingConvention::lammps)
    throw SceneError(scene.file + ": contact.damping = \"exact\" cannot be exported: LAMMPS gran/hooke/history "
                                  "has one gamma_n for every pair (allowed for export-lammps: \"lammps\")");
  if (concave && scene.initial_from.empty())
    throw SceneError(scene.file + ": initial.from = \"\": export-lammps of a concave scene needs the homogeneous "
                                  "state as a trajectory.h5 (allowed: an existing homogeneous-shear trajectory.h5)");

  const ContactParams c =
      make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
  const double gamma_n = c.gamma_n_reference, gamma_t = c.gamma_t_over_gamma_n * gamma_n;
  const double t_c = contact_time(scene.k_n, reference_m_eff, gamma_n);
  const double dt = scene_timestep(scene);
  const double gdot = scene.shear_rate;
  // The steps of granular-sim's run (a concave scene is exported from initial.from: no compression).
  const Schedule sched = make_schedule(scene, dt);
  const std::int64_t ns = sched.sample, ncomp = sched.compress, nprep_sim = sched.prepare, nmeas = sched.measure;
  // Averaging fixes report on multiples of ns: the preparation is rounded up to one (>= ns).
  const std::int64_t nprep = std::max<std::int64_t>(ns, (nprep_sim + ns - 1) / ns * ns);
  if (!concave && ncomp < 1)
    throw SceneError(fmt::format("{}: run.strain_compress = {:g} is shorter than one step (allowed for "
                                 "export-lammps: at least gdot*dt = {:g})", scene.file, scene.strain_compress,
                                 gdot * dt));

  const State st = concave ? initial_from_state(scene) : inserted_state(scene);
  const std::size_t n = st.diameter.size();
  const auto& L = scene.cell_size;
  const double V = scene.wall_velocity(), z0 = 0.5 * L[2];
  const auto layers = concave ? std::llround(L[2] / scene.layer_thickness) : 0;

  LammpsDeck out;
  out.particles = static_cast<std::int64_t>(n);
  out.data = data_file(scene, st, concave);

  std::string d;
  auto line = [&](const std::string& text) { d += text + "\n"; };
  line(fmt::format("# LAMMPS input deck written by granular-sim export-lammps (granular-diffusion {})", GRANULAR_VERSION));
  line(fmt::format("# scene: {}", scene.file));
  line(fmt::format("# seed: {}", scene.seed));
  line("# Run in this folder: lmp -in in.lammps   or   mpirun -np K lmp -in in.lammps");
  line("# Then: granular-analysis import-lammps dump.meas.lammpstrj --stress stress.txt --deck in.lammps"
       + std::string(concave ? " --layer-stress layer_stress.txt" : "") + " --out .");
  line("# Outputs: dump.meas.lammpstrj (a frame every run.sample_every strain of the measuring window,");
  line("# its first step included), stress.txt (interval-averaged pressure tensors; its first line");
  line("# '#granular-lammps-params;...' holds the run parameters for the importer)" +
       std::string(concave ? ", layer_stress.txt (contact stress per layer, summed per-atom virials)." : "."));
  line(fmt::format("# Derived: gamma_n = {:.12g} (d-d pair, e_n = {:g}), t_c = {:.12g}, dt = t_c*{:g} = {:.12g};",
                   gamma_n, scene.restitution, t_c, scene.dt_over_tc, dt));
  line(fmt::format("# steps: compress {} prepare {} (granular-sim: {}) measure {} sample every {}", ncomp, nprep,
                   nprep_sim, nmeas, ns));
  line("# The scene after --set overrides:");
  {
    std::size_t a = 0;
    const std::string& t = scene.resolved_toml;
    while (a < t.size()) {
      std::size_t b = t.find('\n', a);
      if (b == std::string::npos) b = t.size();
      line("#scene| " + t.substr(a, b - a));
      a = b + 1;
    }
  }
  line("");
  line("units           lj");
  line("atom_style      sphere");
  line("atom_modify     map array");
  line("dimension       3");
  line(concave ? "boundary        p p f" : "boundary        p p p");
  line("comm_modify     vel yes");
  line("read_data       data.lammps");
  line("");
  line(fmt::format("pair_style      gran/hooke/history {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1", scene.k_n,
                   scene.kt_over_kn * scene.k_n, gamma_n, gamma_t, scene.friction));
  line("pair_coeff      * *");
  line(fmt::format("neighbor        {:.17g} bin", scene.skin));
  line("neigh_modify    delay 0 every 1 check yes");
  line(fmt::format("timestep        {:.17g}", dt));

  // The run parameters for the importer (lammps/include/granular_lammps/params.hpp).
  const auto real = [](double v) { return fmt::format("{:.17g}", v); };
  const auto whole = [](auto v) { return fmt::format("{}", v); };
  std::vector<std::pair<std::string, std::string>> items = {
      {"flow", scene.flow},       {"N", whole(n)},          {"Lx", real(L[0])},
      {"Ly", real(L[1])},         {"Lz", real(L[2])},       {"seed", whole(scene.seed)},
      {"gdot", real(gdot)},       {"dt", real(dt)},         {"nsample", whole(ns)},
      {"ncompress", whole(ncomp)}, {"nprepare", whole(nprep)}, {"nmeasure", whole(nmeas)},
      {"kn", real(scene.k_n)},    {"kt", real(scene.kt_over_kn * scene.k_n)}, {"gamman", real(gamma_n)},
      {"gammat", real(gamma_t)},  {"xmu", real(scene.friction)}, {"skin", real(scene.skin)}};
  if (concave)
    items.insert(items.end(), {{"g", real(scene.g)},
                               {"wall_velocity", real(V)},
                               {"wall_thickness", real(scene.wall_thickness)},
                               {"flow_height", real(scene.flow_height())},
                               {"layer_thickness", real(scene.layer_thickness)},
                               {"layers", whole(layers)}});
  const std::string params = granular_lammps::format_params(items);

  if (!concave) {
    line("fix             integ all nve/sphere");
    line("compute         tdef all temp/deform");
    line("compute         pc all pressure NULL virial");
    line("compute         pk all pressure tdef ke");
    line("thermo_style    custom step c_tdef c_pc c_pk c_pc[5] c_pk[5] xz vol");
    line("thermo_modify   lost error norm no flush yes");
    line(fmt::format("thermo          {}", 10 * ns));
    line("");
    line("# ---- compression to cell.size while shearing (edges linear in time, affine positions)");
    line("print           \"granular: compression run\"");
    line(fmt::format("fix             def all deform 1 x final 0 {0:.17g} y final 0 {1:.17g} z final 0 {2:.17g} xz erate "
                     "{3:.17g} remap v flip yes units box", L[0], L[1], L[2], gdot));
    line(fmt::format("run             {}", ncomp));
    line("unfix           def");
    line("");
    line("# Net momentum removed relative to the streaming profile gdot (z - zlo).");
    line("variable        mz atom mass*(z-zlo)");
    line("compute         mzsum all reduce sum v_mz");
    line("thermo_style    custom step c_mzsum");
    line("run             0 post no");
    line(fmt::format("variable        vshift equal $({:.17g}*c_mzsum/mass(all))", gdot));
    line("velocity        all zero linear");
    line("velocity        all set ${vshift} 0.0 0.0 sum yes units box");
    line("uncompute       mzsum");
    line("thermo_style    custom step c_tdef c_pc c_pk c_pc[5] c_pk[5] xz vol");
    line("thermo_modify   lost error norm no flush yes");
    line("");
    line("# ---- shear at fixed volume; step 0 = start of the preparation");
    line("reset_timestep  0");
    line(fmt::format("fix             def all deform 1 xz erate {:.17g} remap v flip yes", gdot));
    line(fmt::format("variable        vpx atom vx-{:.17g}*(z-zlo)", gdot));
  } else {
    line("group           flow type 1");
    line("group           wbot type 2");
    line("group           wtop type 3");
    line("fix             integ flow nve/sphere");
    line(fmt::format("fix             mbot wbot move linear {:.17g} 0 0", -V));
    line(fmt::format("fix             mtop wtop move linear {:.17g} 0 0", V));
    line(fmt::format("variable        fz atom mass*{:.17g}*(2*(z>{:.17g})-1)", scene.g, z0));
    line("fix             body flow addforce 0.0 0.0 v_fz");
    line("compute         tflow flow temp");
    line("compute         pc all pressure NULL virial");
    line("compute         pk all pressure tflow ke");
    line("thermo_style    custom step c_tflow c_pc c_pk c_pc[5] c_pk[5]");
    line("thermo_modify   lost error norm no flush yes");
    line(fmt::format("thermo          {}", 10 * ns));
    line("variable        vpx atom vx");
    line(fmt::format("compute         slab all chunk/atom bin/1d z 0.0 {:.17g} units box nchunk once", scene.layer_thickness));
    line("compute         sa all stress/atom NULL pair");
  }
  line("print           \"granular: preparation run\"");
  line(fmt::format("run             {}", nprep - ns));
  line("");
  line("# Interval averages start one interval before the measuring window, so that its first frame");
  line("# already has the averages of the interval ending there.");
  line(fmt::format("fix             vpa all ave/atom 1 {0} {0} v_vpx", ns));
  line(fmt::format("fix             pav all ave/time 1 {0} {0} c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] &", ns));
  line("                c_pk[1] c_pk[2] c_pk[3] c_pk[4] c_pk[5] c_pk[6] file stress.txt format \" %.12g\" &");
  line(fmt::format("                title1 \"{}\" &", params));
  line("                title2 \"# TimeStep pc_xx pc_yy pc_zz pc_xy pc_xz pc_yz pk_xx pk_yy pk_zz pk_xy pk_xz pk_yz\"");
  if (concave)
    line(fmt::format("fix             lav all ave/chunk 1 {0} {0} slab c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] "
                     "c_sa[6] norm none file layer_stress.txt format \" %.12g\"", ns));
  line(fmt::format("run             {}", ns));
  line("");
  line("# ---- measuring window");
  line(fmt::format("dump            meas all custom {} dump.meas.lammpstrj id type diameter mass x y z ix iy iz &", ns));
  line("                vx vy vz omegax omegay omegaz f_vpa");
  line("dump_modify     meas sort id format float %.14g");
  line(fmt::format("thermo          {}", ns));
  line("print           \"granular: measuring run\"");
  line(fmt::format("run             {}", nmeas));
  line("print           \"granular: done\"");
  out.deck = d;
  return out;
}

void write_lammps_deck(const LammpsDeck& deck, const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  write_file(out_dir / "data.lammps", deck.data);
  write_file(out_dir / "in.lammps", deck.deck);
}

}  // namespace granular
