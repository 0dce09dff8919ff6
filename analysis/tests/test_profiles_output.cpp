#include <gtest/gtest.h>
#include <hdf5.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/concave/profiles_output.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using granular_analysis::testing::ConcaveSpec;
using granular_analysis::testing::temporary_path;

namespace fs = std::filesystem;

namespace {

ConcaveSpec small_spec() {
  ConcaveSpec spec;
  spec.frames = 45;
  spec.per_layer = 8;
  spec.wall_per_layer = 6;
  return spec;
}

// Profiles and snapshots of a small synthetic run, written once into a scratch directory.
class ProfilesOutput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temporary_path("profiles_out"));
    fs::create_directories(*dir_);
    const fs::path trajectory_path = *dir_ / "trajectory.h5";
    granular_analysis::testing::write_synthetic_concave_trajectory(trajectory_path, small_spec());
    trajectory_ = new Trajectory(trajectory_path);
    samples_ = new LayerSamples(sample_layers(*trajectory_));
    result_ = new ProfilesResult(analyse_profiles(*trajectory_, *samples_, {}));
    write_profiles_vtp(*dir_ / "profiles.vtp", result_->columns, samples_->geometry);
    write_profiles_h5(*dir_ / "profiles.h5", result_->columns, result_->summary);
    entries_ = new std::vector<SnapshotEntry>(write_particle_snapshots(
        *trajectory_, *samples_, result_->profile, *dir_, default_snapshot_every(samples_->size())));
  }
  static void TearDownTestSuite() {
    delete entries_;
    delete result_;
    delete samples_;
    delete trajectory_;
    fs::remove_all(*dir_);
    delete dir_;
  }

  static vtkSmartPointer<vtkPolyData> read(const fs::path& path) {
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
    return data;
  }

  static fs::path* dir_;
  static Trajectory* trajectory_;
  static LayerSamples* samples_;
  static ProfilesResult* result_;
  static std::vector<SnapshotEntry>* entries_;
};

fs::path* ProfilesOutput::dir_ = nullptr;
Trajectory* ProfilesOutput::trajectory_ = nullptr;
LayerSamples* ProfilesOutput::samples_ = nullptr;
ProfilesResult* ProfilesOutput::result_ = nullptr;
std::vector<SnapshotEntry>* ProfilesOutput::entries_ = nullptr;

}  // namespace

TEST_F(ProfilesOutput, PolylineAlongZWithEveryQuantity) {
  const vtkSmartPointer<vtkPolyData> data = read(*dir_ / "profiles.vtp");
  ASSERT_EQ(data->GetNumberOfPoints(), 20);
  EXPECT_EQ(data->GetNumberOfLines(), 1);
  double bounds[6];
  data->GetBounds(bounds);
  EXPECT_DOUBLE_EQ(bounds[0], 5.0);
  EXPECT_DOUBLE_EQ(bounds[1], 5.0);
  EXPECT_DOUBLE_EQ(bounds[4], 0.5);
  EXPECT_DOUBLE_EQ(bounds[5], 19.5);
  for (const char* name : {"z", "u", "shear_rate", "T", "T_uncorrected", "phi", "inertial_number",
                           "sigma_zz", "sigma_xz", "pressure", "dgradT_over_T", "population",
                           "wall", "u_ci95", "T_ci95"}) {
    vtkDataArray* array = data->GetPointData()->GetArray(name);
    ASSERT_NE(array, nullptr) << name;
    EXPECT_EQ(array->GetNumberOfTuples(), 20) << name;
  }
  double range[2];
  data->GetPointData()->GetArray("wall")->GetRange(range);
  EXPECT_EQ(range[0], 0.0);
  EXPECT_EQ(range[1], 1.0);
  data->GetPointData()->GetArray("z")->GetRange(range);
  EXPECT_DOUBLE_EQ(range[0], 0.5);
  EXPECT_DOUBLE_EQ(range[1], 19.5);
  // u spans the S-shaped profile between the walls' velocities.
  const double V = small_spec().wall_velocity;
  vtkDataArray* u = data->GetPointData()->GetArray("u");
  EXPECT_LT(u->GetTuple1(2), -0.5 * V);
  EXPECT_GT(u->GetTuple1(17), 0.5 * V);
  EXPECT_NEAR(u->GetTuple1(2), result_->profile.u[2], 1e-15);
}

TEST_F(ProfilesOutput, SnapshotsAndCollection) {
  const std::size_t N = trajectory_->particles();
  ASSERT_EQ(entries_->size(), 15u);  // 45 frames: every 3rd (about 20 snapshots)
  for (const SnapshotEntry& entry : *entries_) {
    const vtkSmartPointer<vtkPolyData> data = read(*dir_ / entry.file);
    ASSERT_EQ(data->GetNumberOfPoints(), static_cast<vtkIdType>(N)) << entry.file;
    EXPECT_EQ(data->GetNumberOfVerts(), static_cast<vtkIdType>(N));
    struct Expected {
      const char* name;
      int components;
      double lo, hi;
    };
    for (const Expected& e : {Expected{"radius", 1, 0.45, 0.55}, Expected{"species", 1, 0, 2},
                              Expected{"wall", 1, 0, 1}, Expected{"id", 1, 0, double(N - 1)},
                              Expected{"velocity", 3, -1, 1}, Expected{"angular_velocity", 3, -1, 1},
                              Expected{"peculiar_velocity", 3, -1, 1}}) {
      vtkDataArray* array = data->GetPointData()->GetArray(e.name);
      ASSERT_NE(array, nullptr) << e.name;
      EXPECT_EQ(array->GetNumberOfTuples(), static_cast<vtkIdType>(N)) << e.name;
      EXPECT_EQ(array->GetNumberOfComponents(), e.components) << e.name;
      double range[2];
      array->GetRange(range, e.components == 1 ? 0 : -1);
      EXPECT_GE(range[0], e.lo) << e.name;
      EXPECT_LE(range[1], e.hi) << e.name;
    }
    double bounds[6];
    data->GetBounds(bounds);
    EXPECT_GE(bounds[0], 0.0);
    EXPECT_LE(bounds[1], 10.0);  // x wrapped for display
    EXPECT_GE(bounds[4], 0.0);
    EXPECT_LE(bounds[5], 20.0);
  }

  // The .pvd is XML: a Collection whose DataSets name existing files at the frame times.
  vtkNew<vtkXMLDataParser> parser;
  const std::string pvd = (*dir_ / "snapshots.pvd").string();
  parser->SetFileName(pvd.c_str());
  ASSERT_EQ(parser->Parse(), 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  ASSERT_NE(collection, nullptr);
  ASSERT_EQ(collection->GetNumberOfNestedElements(), static_cast<int>(entries_->size()));
  for (int k = 0; k < collection->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* dataset = collection->GetNestedElement(k);
    EXPECT_STREQ(dataset->GetName(), "DataSet");
    const char* file = dataset->GetAttribute("file");
    ASSERT_NE(file, nullptr);
    EXPECT_TRUE(fs::exists(*dir_ / file)) << file;
    double timestep = 0.0;
    ASSERT_EQ(dataset->GetScalarAttribute("timestep", timestep), 1);
    EXPECT_DOUBLE_EQ(timestep, trajectory_->time()[3 * static_cast<std::size_t>(k)]);
  }
  // Nothing half-written is left.
  for (const auto& entry : fs::recursive_directory_iterator(*dir_))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST_F(ProfilesOutput, Hdf5HoldsTheSameArrays) {
  const hid_t file = H5Fopen((*dir_ / "profiles.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const ProfileColumn& column : result_->columns) {
    const hid_t set = H5Dopen2(file, column.name.c_str(), H5P_DEFAULT);
    ASSERT_GE(set, 0) << column.name;
    std::vector<double> values(20);
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    for (std::size_t l = 0; l < 20; ++l)
      if (std::isfinite(column.values[l])) {
        EXPECT_EQ(values[l], column.values[l]) << column.name;
      }
    H5Dclose(set);
  }
  EXPECT_GT(H5Aexists(file, "summary_json"), 0);
  H5Fclose(file);
}

TEST_F(ProfilesOutput, TableHasAHeaderAndARowPerLayer) {
  std::ostringstream out;
  write_profiles_table(out, result_->columns, "trajectory.h5");
  std::istringstream in(out.str());
  std::string line;
  int rows = 0;
  bool named = false;
  while (std::getline(in, line)) {
    if (line.starts_with("#")) {
      named = named || line.find(" 2:z 3:wall 4:population 5:population_ci95 6:u 7:u_ci95") !=
                           std::string::npos;
      continue;
    }
    ++rows;
  }
  EXPECT_TRUE(named) << out.str().substr(0, 400);
  EXPECT_EQ(rows, 20);
}
