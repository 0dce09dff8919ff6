// The references of the scaling claims and their statistics (basis.hpp) against values worked
// out by hand: linear interpolation of the scaled node values with the delta-method variance, the
// layer-piece refit of a per-lag table, the level factor, and the offset, excess and within-flow
// statistics on synthetic points whose answer is known.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "granular_analysis/claims/basis.hpp"
#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace fs = std::filesystem;
using namespace granular_analysis;

namespace {

constexpr double basis_z = 1.959963984540054;

// A homogeneous node with whole-cell D (intercept forms equal to the origin fits).
ReferenceNode basis_node(const std::string& run, double phi, double T, double gdot, double t, ClaimEstimate Dyy,
                         ClaimEstimate Dxx) {
  ReferenceNode n;
  n.run = run;
  n.phi = phi;
  n.T = T;
  n.shear_rate = gdot;
  n.student_t = t;
  n.D_yy = Dyy;
  n.D_xx = Dxx;
  n.D_yy_intercept = Dyy;
  n.D_xx_intercept = Dxx;
  return n;
}

std::shared_ptr<Reference> basis_whole_cell(std::vector<ReferenceNode> nodes) {
  auto r = std::make_shared<Reference>();
  r->kind = Reference::Kind::whole_cell;
  r->id = "wc10";
  r->nodes = std::move(nodes);
  return r;
}

// The two nodes of the whole-cell test: phi 0.50 and 0.60.
//   A: T = 4, gdot = 0.5, t = t_3, D_yy = 0.02 +- 0.002, D_xx = 0.03 +- 0.006
//   B: T = 1, gdot = 0.25, t = t_4, D_yy = 0.005 +- 0.001, D_xx = 0.01 +- 0.002
std::shared_ptr<Reference> basis_two_nodes() {
  return basis_whole_cell({basis_node("A", 0.50, 4.0, 0.5, student_t_975(3), {0.02, 0.002}, {0.03, 0.006}),
                           basis_node("B", 0.60, 1.0, 0.25, student_t_975(4), {0.005, 0.001}, {0.01, 0.002})});
}

// A scratch folder under the test's working directory, removed at the end of the test.
struct BasisScratch {
  fs::path dir;
  BasisScratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::current_path() / fmt::format("basis_scratch_{}_{}_{}", info->test_suite_name(), info->name(), getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~BasisScratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  BasisScratch(const BasisScratch&) = delete;
  BasisScratch& operator=(const BasisScratch&) = delete;
};

// layer_control_msd.dat as layer_control.cpp writes it: lag_frames lag_time tau pairs, then
// xx_instantaneous (window, B blocks), xx_time_averaged (...), yy (...). Block b of a component is
// its window value times (1 + eps[b]).
void basis_write_lag_table(const fs::path& file, double T, const std::vector<double>& lag_times,
                           const std::function<double(double)>& xx, const std::function<double(double)>& yy,
                           const std::vector<double>& eps_xx, const std::vector<double>& eps_yy) {
  const std::size_t B = eps_xx.size();
  std::ofstream o(file);
  o << fmt::format("# granular-analysis layer-control: pooled layer-piece MSD per lag (B = {} blocks), "
                   "T = {:.10g}, shear_rate = 0.1\n",
                   B, T);
  o << "# lag_frames lag_time tau pairs  xx_instantaneous: window block_1..block_B  "
       "xx_time_averaged: window blocks  yy: window blocks\n";
  for (std::size_t j = 0; j < lag_times.size(); ++j) {
    const double t = lag_times[j];
    o << fmt::format("{} {:.17g} {:.17g} {}", j + 1, t, t * std::sqrt(T), 1000);
    const double xa = xx(t), ta = 3.0 * xx(t) + 1.0, ya = yy(t);
    o << fmt::format(" {:.17g}", xa);
    for (std::size_t b = 0; b < B; ++b) o << fmt::format(" {:.17g}", xa * (1.0 + eps_xx[b]));
    // The time-averaged xx: different numbers, which the fit must not pick up.
    o << fmt::format(" {:.17g}", ta);
    for (std::size_t b = 0; b < B; ++b) o << fmt::format(" {:.17g}", ta * (1.0 - eps_xx[b]));
    o << fmt::format(" {:.17g}", ya);
    for (std::size_t b = 0; b < B; ++b) o << fmt::format(" {:.17g}", ya * (1.0 + eps_yy[b]));
    o << '\n';
  }
}

// Lags 0.05 .. 0.5 (T = 4: tau = 2 t = 0.1 .. 1.0).
std::vector<double> basis_lags() {
  std::vector<double> t;
  for (int j = 1; j <= 10; ++j) t.push_back(0.05 * j);
  return t;
}

const std::vector<double> basis_eps_xx{0.01, -0.01, 0.02, -0.02};
const std::vector<double> basis_eps_yy{0.03, -0.03, 0.0, 0.0};

// Standard error of the mean of the blocks D (1 + eps_b): D sd(eps) / sqrt(B).
double basis_block_se(double D, const std::vector<double>& eps) {
  double m = 0.0;
  for (double e : eps) m += e / static_cast<double>(eps.size());
  double ss = 0.0;
  for (double e : eps) ss += (e - m) * (e - m);
  return D * std::sqrt(ss / static_cast<double>(eps.size() - 1)) / std::sqrt(static_cast<double>(eps.size()));
}

// A concave point of run `run` at phi with a scaled value v of every quantity and relative
// standard error se_rel (ci95 = t se).
ScaledPoint basis_point(const std::string& run, double phi, double v, double se_rel) {
  ScaledPoint p;
  p.cluster = run;
  p.phi = phi;
  p.student_t = student_t_975(3);
  const ClaimEstimate e{v, p.student_t * se_rel * v};
  p.yy_gdot = p.xx_gdot = p.yy_sqrtT = p.xx_sqrtT = e;
  p.D_yy = p.D_xx = {1.0, 0.1};
  p.D_yy_intercept = p.D_xx_intercept = {1.0, 0.1};
  p.tau_lo = 0.2;
  p.tau_hi = 2.0;
  return p;
}

// Three nodes at phi 0.50, 0.55, 0.60 with D_yy / gdot = 0.04, 0.03, 0.015 and the given
// relative ci95 of D.
std::shared_ptr<Reference> basis_three_nodes(double ci_rel) {
  const double t = student_t_975(3);
  const auto node = [&](const std::string& run, double phi, double D) {
    return basis_node(run, phi, 1.0, 1.0, t, {D, ci_rel * D}, {D, ci_rel * D});
  };
  return basis_whole_cell({node("h50", 0.50, 0.04), node("h55", 0.55, 0.03), node("h60", 0.60, 0.015)});
}

}  // namespace

TEST(BasisReference, WholeCellInterpolatesTheScaledNodeValues) {
  const auto ref = basis_two_nodes();
  ASSERT_TRUE(ref->usable());
  EXPECT_EQ(ref->sources(), 2u);
  const double t3 = student_t_975(3), t4 = student_t_975(4);
  // Relative standard errors of the nodes' D: (ci95 / t) / D.
  const double yyA = 0.1 / t3, yyB = 0.2 / t4, xxA = 0.2 / t3, xxB = 0.2 / t4;

  // Midway: D_yy / gdot = 0.04 and 0.02 -> 0.03; weights d ln H / d ln v = 2/3, 1/3.
  ReferenceAt at = ref->at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.03, 1e-15);
  EXPECT_NEAR(at.var_lnH, 4.0 / 9.0 * yyA * yyA + 1.0 / 9.0 * yyB * yyB, 1e-15);
  ASSERT_EQ(at.source.size(), 2u);
  EXPECT_EQ(at.source[0], 0u);
  EXPECT_EQ(at.source[1], 1u);
  EXPECT_NEAR(at.weight[0], 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(at.weight[1], 1.0 / 3.0, 1e-14);
  EXPECT_NEAR(at.se_rel[0], yyA, 1e-15);
  EXPECT_NEAR(at.se_rel[1], yyB, 1e-15);

  // D_yy / (d sqrt T) = 0.02 / 2 and 0.005 / 1 -> 0.0075, the same weights.
  at = ref->at_phi(0.55, claim_nan, claim_nan, Quantity::yy_sqrtT, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.0075, 1e-15);
  EXPECT_NEAR(at.var_lnH, 4.0 / 9.0 * yyA * yyA + 1.0 / 9.0 * yyB * yyB, 1e-15);

  // A quarter of the way: D_xx / gdot = 0.06 and 0.04 -> 0.055; weights 0.75 * 0.06 / 0.055 and
  // 0.25 * 0.04 / 0.055.
  at = ref->at_phi(0.525, claim_nan, claim_nan, Quantity::xx_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.055, 1e-15);
  const double a = 0.045 / 0.055, b = 0.01 / 0.055;
  EXPECT_NEAR(at.var_lnH, a * a * xxA * xxA + b * b * xxB * xxB, 1e-15);
  // D_xx / (d sqrt T) = 0.015 and 0.01 -> 0.01375.
  at = ref->at_phi(0.525, claim_nan, claim_nan, Quantity::xx_sqrtT, FitForm::origin);
  EXPECT_NEAR(at.H, 0.01375, 1e-15);

  // The end nodes themselves, and nothing outside [0.50, 0.60].
  EXPECT_NEAR(ref->at_phi(0.50, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).H, 0.04, 1e-15);
  EXPECT_NEAR(ref->at_phi(0.60, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).H, 0.02, 1e-15);
  EXPECT_FALSE(ref->at_phi(0.4999, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);
  EXPECT_FALSE(ref->at_phi(0.6001, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);
  EXPECT_FALSE(ref->at_phi(claim_nan, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);

  // at() takes the point's phi.
  ScaledPoint p;
  p.phi = 0.55;
  EXPECT_NEAR(ref->at(p, Quantity::yy_gdot, FitForm::origin).H, 0.03, 1e-15);
}

TEST(BasisReference, WholeCellSkipsANodeWithoutAValue) {
  // A middle node without D_yy: the curve goes from the first node to the last.
  auto ref = basis_two_nodes();
  ReferenceNode mid = basis_node("M", 0.55, 1.0, 1.0, student_t_975(3), {claim_nan, 0.001}, {0.5, 0.05});
  ref->nodes.insert(ref->nodes.begin() + 1, mid);
  ReferenceAt at = ref->at_phi(0.575, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.25 * 0.04 + 0.75 * 0.02, 1e-15);
  EXPECT_EQ(at.source[0], 0u);
  EXPECT_EQ(at.source[1], 2u);
  // D_xx of the middle node (0.5 / 1) is used for xx: 0.5 * 0.5 + 0.5 * 0.04.
  at = ref->at_phi(0.575, claim_nan, claim_nan, Quantity::xx_gdot, FitForm::origin);
  EXPECT_NEAR(at.H, 0.5 * 0.5 + 0.5 * 0.04, 1e-15);
  // One node alone is no curve.
  const auto one = basis_whole_cell({ref->nodes.front()});
  EXPECT_FALSE(one->usable());
  EXPECT_FALSE(one->at_phi(0.50, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);
}

TEST(BasisLayerPieceFit, RecoversDOverAWindowOfRescaledLags) {
  const BasisScratch scratch;
  const fs::path file = scratch.dir / "layer_control_msd.dat";
  // msd = 2 D t exactly: D_xx = 0.3, D_yy = 0.2.
  basis_write_lag_table(file, 4.0, basis_lags(), [](double t) { return 0.6 * t; },
                        [](double t) { return 0.4 * t; }, basis_eps_xx, basis_eps_yy);
  ReferenceNode node = basis_node("h", 0.55, 4.0, 0.1, student_t_975(3), {1.0, 0.1}, {1.0, 0.1});
  node.table = read_lag_table(file);
  const LagTable& t = node.table;
  ASSERT_EQ(t.blocks, 4u);
  ASSERT_EQ(t.lag_time.size(), 10u);
  ASSERT_EQ(t.tau.size(), 10u);
  EXPECT_NEAR(t.tau[2], 0.3, 1e-15);
  EXPECT_NEAR(t.msd[0][4], 0.6 * 0.25, 1e-15);   // xx instantaneous, not time-averaged
  EXPECT_NEAR(t.msd[1][4], 0.4 * 0.25, 1e-15);   // yy
  ASSERT_EQ(t.block_msd[1].size(), 4u);
  EXPECT_NEAR(t.block_msd[1][0][4], 0.4 * 0.25 * 1.03, 1e-15);
  EXPECT_NEAR(t.block_msd[0][3][4], 0.6 * 0.25 * 0.98, 1e-15);

  // tau in [0.3, 0.7]: lags 3..7 (5 lags).
  NodeFit f = layer_piece_fit(node, 1, 0.3, 0.7, FitForm::origin);
  EXPECT_NEAR(f.D, 0.2, 1e-12);
  EXPECT_NEAR(f.se, basis_block_se(0.2, basis_eps_yy), 1e-12);
  f = layer_piece_fit(node, 0, 0.3, 0.7, FitForm::origin);
  EXPECT_NEAR(f.D, 0.3, 1e-12);
  EXPECT_NEAR(f.se, basis_block_se(0.3, basis_eps_xx), 1e-12);
  // Every lag (the table's own range); a window the table does not cover (it stops at tau 1.0,
  // the window asks for 10) is refused rather than fitted over a shorter one.
  EXPECT_NEAR(layer_piece_fit(node, 1, 0.1, 1.0, FitForm::origin).D, 0.2, 1e-12);
  EXPECT_TRUE(std::isnan(layer_piece_fit(node, 1, 0.0, 10.0, FitForm::origin).D));
  EXPECT_TRUE(std::isnan(layer_piece_fit(node, 1, 0.8, 1.3, FitForm::origin).D));
  // Exactly 3 lags (tau 0.8, 0.9, 1.0) is enough; 2 (tau 0.3, 0.4) and none are not.
  EXPECT_NEAR(layer_piece_fit(node, 1, 0.8, 1.0, FitForm::origin).D, 0.2, 1e-12);
  NodeFit few = layer_piece_fit(node, 1, 0.3, 0.4, FitForm::origin);
  EXPECT_TRUE(std::isnan(few.D));
  EXPECT_TRUE(std::isnan(few.se));
  EXPECT_TRUE(std::isnan(layer_piece_fit(node, 1, 2.0, 3.0, FitForm::origin).D));
  EXPECT_TRUE(std::isnan(layer_piece_fit(node, 1, claim_nan, 1.0, FitForm::origin).D));
  // A node without a table has no layer-piece value.
  EXPECT_TRUE(std::isnan(layer_piece_fit(ReferenceNode{}, 1, 0.0, 1.0, FitForm::origin).D));
}

TEST(BasisLayerPieceFit, InterceptFormRecoversDOfAnOffsetLine) {
  const BasisScratch scratch;
  const fs::path file = scratch.dir / "layer_control_msd.dat";
  // msd = a + 2 D t: a = 0.05, D_yy = 0.2, D_xx = 0.3 (a = 0.02).
  basis_write_lag_table(file, 4.0, basis_lags(), [](double t) { return 0.02 + 0.6 * t; },
                        [](double t) { return 0.05 + 0.4 * t; }, basis_eps_xx, basis_eps_yy);
  ReferenceNode node;
  node.table = read_lag_table(file);
  const NodeFit i = layer_piece_fit(node, 1, 0.3, 0.7, FitForm::intercept);
  EXPECT_NEAR(i.D, 0.2, 1e-12);
  EXPECT_NEAR(i.se, basis_block_se(0.2, basis_eps_yy), 1e-12);
  EXPECT_NEAR(layer_piece_fit(node, 0, 0.3, 0.7, FitForm::intercept).D, 0.3, 1e-12);
  // Through the origin the intercept biases D upwards: sum t (a + 2 D t) / (2 sum t^2) =
  // D + a sum t / (2 sum t^2) over t = 0.15 .. 0.35.
  double st = 0.0, st2 = 0.0;
  for (int j = 3; j <= 7; ++j) {
    st += 0.05 * j;
    st2 += 0.0025 * j * j;
  }
  EXPECT_NEAR(layer_piece_fit(node, 1, 0.3, 0.7, FitForm::origin).D, 0.2 + 0.05 * st / (2.0 * st2), 1e-12);
}

TEST(BasisLayerPieceFit, LayerPiecesReferenceUsesEachNodesRefit) {
  const BasisScratch scratch;
  // Two homogeneous runs: D_yy = 0.2 (gdot 0.1) and 0.05 (gdot 0.05); D/(gdot d^2) = 2 and 1.
  basis_write_lag_table(scratch.dir / "a.dat", 4.0, basis_lags(), [](double t) { return 0.6 * t; },
                        [](double t) { return 0.4 * t; }, basis_eps_xx, basis_eps_yy);
  basis_write_lag_table(scratch.dir / "b.dat", 4.0, basis_lags(), [](double t) { return 0.2 * t; },
                        [](double t) { return 0.1 * t; }, basis_eps_xx, basis_eps_xx);
  auto ref = std::make_shared<Reference>();
  ref->kind = Reference::Kind::layer_pieces;
  ref->nodes = {basis_node("a", 0.50, 4.0, 0.1, student_t_975(3), {9.0, 0.1}, {9.0, 0.1}),
                basis_node("b", 0.60, 4.0, 0.05, student_t_975(3), {9.0, 0.1}, {9.0, 0.1})};
  EXPECT_FALSE(ref->usable());  // no tables yet
  ref->nodes[0].table = read_lag_table(scratch.dir / "a.dat");
  ref->nodes[1].table = read_lag_table(scratch.dir / "b.dat");
  ASSERT_TRUE(ref->usable());
  const ReferenceAt at = ref->at_phi(0.55, 0.3, 0.7, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 1.5, 1e-12);  // not the whole-cell D (9)
  const double sa = basis_block_se(1.0, basis_eps_yy), sb = basis_block_se(1.0, basis_eps_xx);
  EXPECT_NEAR(at.var_lnH, (1.0 / 9.0) * (4.0 * sa * sa + sb * sb), 1e-12);
  // D_yy / (d sqrt T) = 0.2 / 2 and 0.05 / 2.
  EXPECT_NEAR(ref->at_phi(0.55, 0.3, 0.7, Quantity::yy_sqrtT, FitForm::origin).H, 0.0625, 1e-12);
  // A window with fewer than 3 lags leaves no curve.
  EXPECT_FALSE(ref->at_phi(0.55, 0.3, 0.4, Quantity::yy_gdot, FitForm::origin).ok);
}

TEST(BasisLayerPieceFit, TableWithoutBlockCountIsRefused) {
  const BasisScratch scratch;
  const fs::path file = scratch.dir / "layer_control_msd.dat";
  {
    std::ofstream o(file);
    o << "# no block count\n1 0.1 0.2 100 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1\n";
  }
  EXPECT_THROW(read_lag_table(file), InputError);
  EXPECT_THROW(read_lag_table(scratch.dir / "absent.dat"), InputError);
  {
    std::ofstream o(file);
    o << "# (B = 4 blocks)\n1 0.1 0.2 100 1 1 1\n";  // too few columns
  }
  EXPECT_THROW(read_lag_table(file), InputError);
}

TEST(BasisReference, LevelScalesItsBaseByOneFactorPerQuantity) {
  const std::shared_ptr<const Reference> base = basis_two_nodes();
  Reference level;
  level.kind = Reference::Kind::level;
  level.id = "g0_L10";
  level.base = base;
  const std::size_t yy_gdot = 0, yy_sqrtT = 2;
  level.ln_factor[yy_gdot][0] = 0.1;
  level.ln_factor_se[yy_gdot][0] = 0.05;
  level.ln_factor[yy_gdot][1] = -0.2;
  level.ln_factor_se[yy_gdot][1] = 0.03;
  level.ln_factor[yy_sqrtT][0] = 0.0;
  level.ln_factor_se[yy_sqrtT][0] = 0.0;
  ASSERT_TRUE(level.usable());
  EXPECT_EQ(level.sources(), 3u);

  const ReferenceAt b = base->at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ReferenceAt at = level.at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.03 * std::exp(0.1), 1e-15);
  EXPECT_NEAR(at.var_lnH, b.var_lnH + 0.05 * 0.05, 1e-15);
  // The factor is one more noise source, after the base's nodes.
  ASSERT_EQ(at.source.size(), 3u);
  EXPECT_EQ(at.source[2], 2u);
  EXPECT_DOUBLE_EQ(at.weight[2], 1.0);
  EXPECT_DOUBLE_EQ(at.se_rel[2], 0.05);
  // The intercept form has its own factor (the base's intercept D equal the origin ones here).
  at = level.at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::intercept);
  EXPECT_NEAR(at.H, 0.03 * std::exp(-0.2), 1e-15);
  EXPECT_NEAR(at.var_lnH, b.var_lnH + 0.03 * 0.03, 1e-15);
  // A zero factor leaves the base's value.
  at = level.at_phi(0.55, claim_nan, claim_nan, Quantity::yy_sqrtT, FitForm::origin);
  EXPECT_NEAR(at.H, 0.0075, 1e-15);
  // Outside the base's range, or without a finite factor, no value.
  EXPECT_FALSE(level.at_phi(0.65, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);
  level.ln_factor[yy_gdot][0] = claim_nan;
  EXPECT_FALSE(level.at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).ok);
}

TEST(BasisMeanOffset, RecoversAKnownOffsetWithTheIntervalWorkedOutByHand) {
  // A noise-free reference: the interval comes from the points alone.
  const auto ref = basis_three_nodes(0.0);
  std::vector<ScaledPoint> pts;
  for (int r = 0; r < 3; ++r)
    for (int l = 0; l < 4; ++l) {
      const double phi = 0.505 + 0.025 * l + 0.005 * r;
      const double H = ref->at_phi(phi, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).H;
      pts.push_back(basis_point("run" + std::to_string(r), phi, std::exp(0.2) * H, 0.01));
    }
  pts.push_back(basis_point("run0", 0.65, 1.0, 0.01));  // outside the reference
  pts.push_back(basis_point("run1", 0.55, 0.0, 0.01));  // no value
  const Offset o = mean_offset(*ref, pts, Quantity::yy_gdot, FitForm::origin);
  EXPECT_NEAR(o.estimate.value, 0.2, 1e-12);
  EXPECT_EQ(o.points, 12u);
  EXPECT_EQ(o.runs, 3u);
  EXPECT_EQ(o.outside_range, 1u);
  // Each run: own variance 4 * 0.01^2 / 16, scatter 0; over 3 runs: sum / 9.
  EXPECT_NEAR(o.estimate.ci95, basis_z * std::sqrt(3.0 * 0.0001 / 4.0 / 9.0), 1e-12);
  EXPECT_LE(std::abs(o.estimate.value - 0.2), o.estimate.ci95);
}

TEST(BasisMeanOffset, TheScatterOfARunsLayersWinsOverTheirOwnErrors) {
  const auto ref = basis_three_nodes(0.0);
  const double H = 0.03;  // at the middle node
  std::vector<ScaledPoint> pts{basis_point("r", 0.55, std::exp(0.1) * H, 1e-4),
                               basis_point("r", 0.55, std::exp(0.3) * H, 1e-4)};
  const Offset o = mean_offset(*ref, pts, Quantity::yy_gdot, FitForm::origin);
  EXPECT_NEAR(o.estimate.value, 0.2, 1e-12);
  // Scatter: ((0.1)^2 + (0.1)^2) / ((n - 1) n) = 0.01.
  EXPECT_NEAR(o.estimate.ci95, basis_z * 0.1, 1e-9);
}

TEST(BasisMeanOffset, TheReferencesNoiseEntersOnce) {
  // Every point at the middle node (5% relative ci95 of its D): the node's own relative error
  // enters the interval in full, whatever the number of points.
  const auto ref = basis_three_nodes(0.05);
  const double se_node = 0.05 / student_t_975(3);
  std::vector<ScaledPoint> pts;
  for (int r = 0; r < 4; ++r)
    for (int l = 0; l < 5; ++l) pts.push_back(basis_point("run" + std::to_string(r), 0.55, std::exp(0.2) * 0.03, 0.01));
  const Offset o = mean_offset(*ref, pts, Quantity::yy_gdot, FitForm::origin);
  EXPECT_NEAR(o.estimate.value, 0.2, 1e-12);
  const double own = 4.0 * (5.0 * 0.0001 / 25.0) / 16.0;
  EXPECT_NEAR(o.estimate.ci95, basis_z * std::sqrt(own + se_node * se_node), 1e-12);
  EXPECT_LE(std::abs(o.estimate.value - 0.2), o.estimate.ci95);
}

TEST(BasisExcessTerms, EachTermIsTheSquaredDeviationLessItsNoise) {
  const auto ref = basis_three_nodes(0.05);
  const double se_node = 0.05 / student_t_975(3);
  // At the middle node: H = 0.03 with var(ln H) = se_node^2; r = 0.3, the point's se 5%.
  std::vector<ScaledPoint> pts{basis_point("a", 0.55, std::exp(0.3) * 0.03, 0.05),
                               basis_point("b", 0.55, 0.03, 0.05), basis_point("c", 0.70, 0.03, 0.05)};
  const PointTerms t = excess_terms(*ref, pts, Quantity::yy_gdot, FitForm::origin, {true, false, true});
  ASSERT_EQ(t.value.size(), 1u);
  EXPECT_EQ(t.outside_range, 1u);
  EXPECT_EQ(t.cluster[0], "a");
  EXPECT_NEAR(t.value[0], 0.09 - 0.0025 - se_node * se_node, 1e-12);
  ASSERT_EQ(t.grad_se[0].size(), 3u);
  EXPECT_NEAR(t.grad_se[0][0], 0.0, 1e-15);
  EXPECT_NEAR(t.grad_se[0][1], -2.0 * 0.3 * se_node, 1e-12);
  EXPECT_NEAR(t.grad_se[0][2], 0.0, 1e-15);
  // No selection: all points.
  EXPECT_EQ(excess_terms(*ref, pts, Quantity::yy_gdot, FitForm::origin, {}).value.size(), 2u);
  // mean_of_terms of one point: its value; the interval needs two clusters.
  const ClaimEstimate m = mean_of_terms(t);
  EXPECT_NEAR(m.value, t.value[0], 1e-15);
  EXPECT_TRUE(std::isnan(m.ci95));
}

namespace {

// 8 runs of 5 strong- and 5 weak-gradient layers at phi 0.51 .. 0.589: the strong ones off the reference
// by a log offset `offset`, the weak ones on it, each with relative noise `sd` (ci95 = t sd v).
struct BasisGroups {
  std::vector<ScaledPoint> points;
  std::vector<bool> strong, weak;
};

BasisGroups basis_groups(const Reference& ref, double offset, double sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  BasisGroups g;
  for (int r = 0; r < 8; ++r)
    for (int l = 0; l < 10; ++l) {
      const bool strong = l % 2 == 0;
      const double phi = 0.51 + 0.018 * (l / 2) + 0.001 * r;
      const double H = ref.at_phi(phi, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin).H;
      const double truth = H * std::exp(strong ? offset : 0.0);
      ScaledPoint p = basis_point("run" + std::to_string(r), phi, truth, sd);
      p.yy_gdot.value = truth * (1.0 + sd * normal(rng));
      g.points.push_back(p);
      g.strong.push_back(strong);
      g.weak.push_back(!strong);
    }
  return g;
}

}  // namespace

TEST(BasisExcessTerms, DifferenceSeesAKnownOffsetOfTheStrongGroup) {
  const auto ref = basis_three_nodes(0.02);
  const BasisGroups g = basis_groups(*ref, 0.3, 0.05, 42);
  const PointTerms s = excess_terms(*ref, g.points, Quantity::yy_gdot, FitForm::origin, g.strong);
  const PointTerms w = excess_terms(*ref, g.points, Quantity::yy_gdot, FitForm::origin, g.weak);
  ASSERT_EQ(s.value.size(), 40u);
  ASSERT_EQ(w.value.size(), 40u);
  const ClaimEstimate ms = mean_of_terms(s), mw = mean_of_terms(w);
  EXPECT_NEAR(ms.value, 0.09, 0.02);
  EXPECT_NEAR(mw.value, 0.0, 0.01);
  const ClaimEstimate diff = difference_of_terms(s, w);
  // 0.3^2 = 0.09, and the interval excludes 0 and covers it.
  EXPECT_GT(diff.value - diff.ci95, 0.0) << diff.value << " +- " << diff.ci95;
  EXPECT_LE(std::abs(diff.value - 0.09), diff.ci95) << diff.value << " +- " << diff.ci95;
  EXPECT_EQ(verdict(diff, Threshold::greater_than(0.0)), "reproduced");
  // The shared part: the reference's noise makes the interval wider than the clusters' alone.
  const ClaimEstimate clusters = cluster_difference(s.value, s.cluster, w.value, w.cluster);
  EXPECT_NEAR(clusters.value, diff.value, 1e-15);
  EXPECT_GT(diff.ci95, clusters.ci95);
}

TEST(BasisExcessTerms, NoOffsetGivesADifferenceWhoseIntervalHoldsZero) {
  const auto ref = basis_three_nodes(0.02);
  const BasisGroups g = basis_groups(*ref, 0.0, 0.05, 42);
  const ClaimEstimate diff =
      difference_of_terms(excess_terms(*ref, g.points, Quantity::yy_gdot, FitForm::origin, g.strong),
                          excess_terms(*ref, g.points, Quantity::yy_gdot, FitForm::origin, g.weak));
  ASSERT_TRUE(std::isfinite(diff.value) && std::isfinite(diff.ci95));
  EXPECT_LE(std::abs(diff.value), diff.ci95) << diff.value << " +- " << diff.ci95;
  EXPECT_LT(std::abs(diff.value), 0.01);
  EXPECT_TRUE(std::isnan(difference_of_terms(PointTerms{}, PointTerms{}).value));
}

TEST(BasisScaledValue, InterceptFormScalesByTheRatioOfTheFits) {
  ScaledPoint p;
  p.yy_gdot = {2.0, 0.2};
  p.xx_sqrtT = {3.0, 0.3};
  p.D_yy = {0.5, 0.05};
  p.D_yy_intercept = {0.6, 0.09};
  p.D_xx = {1.0, 0.1};
  const ClaimEstimate o = scaled_value(p, Quantity::yy_gdot, FitForm::origin);
  EXPECT_DOUBLE_EQ(o.value, 2.0);
  EXPECT_DOUBLE_EQ(o.ci95, 0.2);
  const ClaimEstimate i = scaled_value(p, Quantity::yy_gdot, FitForm::intercept);
  EXPECT_NEAR(i.value, 2.4, 1e-15);
  EXPECT_NEAR(i.ci95, 2.4 * 0.15, 1e-15);  // the intercept form's own relative interval
  // No intercept form of D_xx: no value.
  EXPECT_TRUE(std::isnan(scaled_value(p, Quantity::xx_sqrtT, FitForm::intercept).value));
  EXPECT_STREQ(quantity_name(Quantity::xx_sqrtT), "D_xx_over_d_sqrtT");
  EXPECT_EQ(member_of(Quantity::yy_sqrtT), &ScaledPoint::yy_sqrtT);
}

// A level reference measured against its own base curve: at the phi where the factor was
// measured the base curve's noise cancels (ln H = ln H_base + ln c, and ln c = mean ln S - ln H_base
// there), so var(ln H) is the factor's own noise alone; elsewhere the base's noise returns in part.
TEST(BasisLevelReference, BaseNoiseCancelsWhereTheFactorWasMeasured) {
  const auto base = basis_three_nodes(0.1);
  std::vector<ScaledPoint> centre;
  for (const char* run : {"g0a", "g0b", "g0c"})
    for (int k = 0; k < 4; ++k) centre.push_back(basis_point(run, 0.55, 0.03 * std::exp(0.25), 0.05));
  const Offset o = mean_offset(*base, centre, Quantity::yy_gdot, FitForm::origin);
  EXPECT_NEAR(o.estimate.value, 0.25, 1e-12);
  ASSERT_EQ(o.source_weight.size(), 3u);
  EXPECT_NEAR(o.source_weight[1], -1.0, 1e-12);  // every point sits on node h55
  Reference level;
  level.kind = Reference::Kind::level;
  level.id = "g0_test";
  level.base = base;
  for (int q = 0; q < 4; ++q) {
    level.ln_factor[q][0] = o.estimate.value;
    level.ln_factor_se[q][0] = o.own_se;
    level.ln_factor_weight[q][0] = o.source_weight;
    level.ln_factor_source_se[q][0] = o.source_se_rel;
  }
  ASSERT_TRUE(level.usable());
  const ReferenceAt at = level.at_phi(0.55, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.03 * std::exp(0.25), 1e-12);
  EXPECT_NEAR(at.var_lnH, o.own_se * o.own_se, 1e-15);
  // Half-way to h60: ln H_base has weight 1/2 on h55 and h60 (by value), the factor -1 on h55.
  const ReferenceAt mid = level.at_phi(0.575, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  const ReferenceAt base_mid = base->at_phi(0.575, claim_nan, claim_nan, Quantity::yy_gdot, FitForm::origin);
  ASSERT_TRUE(mid.ok && base_mid.ok);
  const double se = 0.1 / student_t_975(3);
  const double a = base_mid.weight[0], b = base_mid.weight[1];
  EXPECT_NEAR(mid.var_lnH, o.own_se * o.own_se + (a - 1.0) * (a - 1.0) * se * se + b * b * se * se, 1e-12);
}
