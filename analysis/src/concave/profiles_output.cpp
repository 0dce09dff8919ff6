#include "granular_analysis/concave/profiles_output.hpp"
#include "granular_analysis/core/provenance.hpp"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyLine.h>
#include <vtkStringOutputWindow.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLPolyDataWriter.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ostream>
#include <span>
#include <sstream>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_trajectory/hdf5_util.hpp"

namespace fs = std::filesystem;

namespace granular_analysis {

namespace {

// VTK reports its errors on its output window, many lines each: for the time of a write they
// go to a string instead, and the first of them becomes the package's one line.
class VtkErrors {
 public:
  VtkErrors()
      : previous_(vtkOutputWindow::GetInstance()), verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
    previous_->Register(nullptr);
    vtkOutputWindow::SetInstance(capture_);
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);  // VTK 9 logs its errors there too
  }
  ~VtkErrors() {
    vtkLogger::SetStderrVerbosity(verbosity_);
    vtkOutputWindow::SetInstance(previous_);
    previous_->UnRegister(nullptr);
  }
  VtkErrors(const VtkErrors&) = delete;
  VtkErrors& operator=(const VtkErrors&) = delete;

  // The first error VTK gave (the line after its "ERROR: In <source>, line <n>"), without the
  // object's address; "" when it gave none.
  std::string first() const {
    std::istringstream in(capture_->GetOutput());
    std::string line;
    bool error = false;
    while (std::getline(in, line)) {
      if (line.starts_with("ERROR: In")) {
        error = true;
        continue;
      }
      if (!error || line.empty()) continue;
      // Object addresses ("(0x55...)") mean nothing to a reader.
      for (auto at = line.find("(0x"); at != std::string::npos; at = line.find("(0x", at)) {
        const auto close = line.find(')', at);
        if (close == std::string::npos) break;
        line.erase(at > 0 && line[at - 1] == ' ' ? at - 1 : at,
                   close + 1 - (at > 0 && line[at - 1] == ' ' ? at - 1 : at));
      }
      return line.size() > 240 ? line.substr(0, 237) + "..." : line;
    }
    return "";
  }

 private:
  vtkOutputWindow* previous_;
  vtkLogger::Verbosity verbosity_;
  vtkNew<vtkStringOutputWindow> capture_;
};

void write_vtp(const fs::path& target, vtkPolyData* data) {
  write_file_atomically(target, [&](const fs::path& partial) {
    const VtkErrors errors;
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(partial.c_str());
    writer->SetInputData(data);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    errno = 0;
    const int written = writer->Write();
    const int system_error = errno;
    const unsigned long code = writer->GetErrorCode();
    if (written != 1 || code != 0 || !errors.first().empty()) {
      // The writer's own error code says most (a full disk, the file-size limit); VTK's log
      // often holds only its pipeline's "returned failure".
      std::string why;
      switch (code) {
        case vtkErrorCode::OutOfDiskSpaceError:
          why = "out of disk space or beyond the file-size limit";
          break;
        case vtkErrorCode::CannotOpenFileError:
          why = "cannot open the file";
          break;
        case vtkErrorCode::NoError:
          why = errors.first();
          break;
        default:
          why = fmt::format("VTK error code {}", code);
          break;
      }
      if (system_error != 0) why += fmt::format("{}{}", why.empty() ? "" : ": ", std::strerror(system_error));
      if (why.empty()) why = "the writer failed";
      throw InputError(target,
                       "VTK could not write it (" + why + "); nothing of this analysis was put in place");
    }
  });
}

vtkNew<vtkDoubleArray> double_array(const std::string& name, int components, vtkIdType tuples) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name.c_str());
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}

// A column as a dataset with its description (a variable-length UTF-8 attribute).
void double_dataset(hid_t file, const std::string& name, const std::vector<double>& values,
                    const std::string& description) {
  granular::hdf5::write_dataset(file, name, std::span<const double>(values), {values.size()});
  granular::hdf5::write_attr_text(granular::hdf5::open_object(file, name).get(), "description", description);
}

}  // namespace

void write_profiles_table(std::ostream& out, const std::vector<ProfileColumn>& columns,
                          const std::string& trajectory_path) {
  out << "# granular-analysis profiles " << GRANULAR_VERSION << ": layer profiles of "
      << trajectory_path << "\n"
      << "# one row per layer; <name>_ci95 is the 95% block half-width of the column before it; "
         "nan where undefined\n#";
  std::size_t index = 1;
  for (const ProfileColumn& column : columns) {
    out << fmt::format(" {}:{}", index++, column.name);
    if (!column.ci95.empty()) out << fmt::format(" {}:{}_ci95", index++, column.name);
  }
  out << '\n';
  const std::size_t rows = columns.empty() ? 0 : columns.front().values.size();
  for (std::size_t r = 0; r < rows; ++r) {
    bool first = true;
    for (const ProfileColumn& column : columns) {
      const auto put = [&](double v) {
        out << (first ? "" : " ") << (std::isfinite(v) ? fmt::format("{:.9g}", v) : "nan");
        first = false;
      };
      put(column.values[r]);
      if (!column.ci95.empty()) put(column.ci95[r]);
    }
    out << '\n';
  }
}

void write_profiles_h5(const fs::path& target, const std::vector<ProfileColumn>& columns,
                       const nlohmann::json& summary) {
  write_file_atomically(target, [&](const fs::path& partial) {
    granular::hdf5::Handle handle = granular::hdf5::create_file(partial.string());
    const hid_t file = handle.get();
    if (file < 0) throw InputError(partial, "cannot be created");
    try {
      granular::hdf5::write_attr_text(file, "trajectory", summary.value("trajectory", ""));
      granular::hdf5::write_attr_text(file, "analysis_version", GRANULAR_VERSION);
      granular::hdf5::write_attr_text(file, "analysis_commit", analysis_commit());
      granular::hdf5::write_attr_text(file, "summary_json", summary.dump());
      for (const ProfileColumn& column : columns) {
        double_dataset(file, column.name, column.values, column.description);
        if (!column.ci95.empty())
          double_dataset(file, column.name + "_ci95", column.ci95,
                         "95% block half-width of " + column.name);
      }
    } catch (const std::runtime_error& e) {
      throw InputError(partial, e.what());
    }
    if (!granular::hdf5::close_file(handle)) throw InputError(partial, "cannot be closed");
  });
}

void write_profiles_vtp(const fs::path& target, const std::vector<ProfileColumn>& columns,
                        const LayerGeometry& geometry) {
  const auto L = static_cast<vtkIdType>(geometry.count);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkPolyLine> line;
  line->GetPointIds()->SetNumberOfIds(L);
  for (vtkIdType l = 0; l < L; ++l) {
    points->InsertNextPoint(geometry.Lx / 2.0, geometry.Ly / 2.0,
                            geometry.centre(static_cast<std::size_t>(l)));
    line->GetPointIds()->SetId(l, l);
  }
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(line);
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  const auto add = [&](const std::string& name, const std::vector<double>& values) {
    vtkNew<vtkDoubleArray> array = double_array(name, 1, L);
    for (vtkIdType l = 0; l < L; ++l) array->SetValue(l, values[static_cast<std::size_t>(l)]);
    data->GetPointData()->AddArray(array);
  };
  for (const ProfileColumn& column : columns) {
    add(column.name, column.values);
    if (!column.ci95.empty()) add(column.name + "_ci95", column.ci95);
  }
  write_vtp(target, data);
}

std::size_t default_snapshot_every(std::size_t window_frames) {
  return std::max<std::size_t>(1, (window_frames + 19) / 20);
}

std::vector<SnapshotEntry> write_particle_snapshots(const Trajectory& trajectory,
                                                    const LayerSamples& samples,
                                                    const Profile& profile, const fs::path& dir,
                                                    std::size_t every) {
  const LayerGeometry& geometry = samples.geometry;
  const std::vector<std::int64_t> species = trajectory.particle_integers("species");
  const std::vector<std::int64_t> id = trajectory.particle_integers("id");
  const std::vector<double> diameter = trajectory.particle_reals("diameter");
  const auto N = static_cast<vtkIdType>(trajectory.particles());
  create_output_directory(dir / "snapshots");

  std::vector<SnapshotEntry> entries;
  for (std::size_t k = 0; k < samples.size(); k += every) {
    const std::size_t f = samples.first_frame + k;
    const ParticleVectors position = trajectory.frame_vectors("position", f);
    const ParticleVectors velocity = trajectory.frame_vectors("velocity", f);
    const ParticleVectors angular = trajectory.frame_vectors("angular_velocity", f);

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(N);
    vtkNew<vtkCellArray> vertices;
    vtkNew<vtkDoubleArray> radius = double_array("radius", 1, N);
    vtkNew<vtkDoubleArray> v = double_array("velocity", 3, N);
    vtkNew<vtkDoubleArray> w = double_array("angular_velocity", 3, N);
    vtkNew<vtkDoubleArray> peculiar = double_array("peculiar_velocity", 3, N);
    vtkNew<vtkIntArray> kind;
    kind->SetName("species");
    kind->SetNumberOfTuples(N);
    vtkNew<vtkIntArray> wall;
    wall->SetName("wall");
    wall->SetNumberOfTuples(N);
    vtkNew<vtkTypeInt64Array> ids;
    ids->SetName("id");
    ids->SetNumberOfTuples(N);
    for (vtkIdType i = 0; i < N; ++i) {
      const auto p = static_cast<std::size_t>(i);
      const double z = position(i, 2);
      points->SetPoint(i, wrap(position(i, 0), geometry.Lx), wrap(position(i, 1), geometry.Ly), z);
      vertices->InsertNextCell(1, &i);
      radius->SetValue(i, diameter[p] / 2.0);
      v->SetTuple3(i, velocity(i, 0), velocity(i, 1), velocity(i, 2));
      w->SetTuple3(i, angular(i, 0), angular(i, 1), angular(i, 2));
      double mean_x = 0.0;
      if (species[p] == 0) {
        const std::size_t l = geometry.index(z);
        const double gdot = std::isfinite(profile.shear_rate[l]) ? profile.shear_rate[l] : 0.0;
        mean_x = std::isfinite(profile.u[l]) ? profile.u[l] + gdot * (z - geometry.centre(l))
                                             : 0.0;
      } else {
        mean_x = species[p] == 1 ? -geometry.wall_velocity : geometry.wall_velocity;
      }
      peculiar->SetTuple3(i, velocity(i, 0) - mean_x, velocity(i, 1), velocity(i, 2));
      kind->SetValue(i, static_cast<int>(species[p]));
      wall->SetValue(i, species[p] == 0 ? 0 : 1);
      ids->SetValue(i, id[p]);
    }
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetVerts(vertices);
    data->GetPointData()->AddArray(radius);
    data->GetPointData()->AddArray(v);
    data->GetPointData()->AddArray(w);
    data->GetPointData()->AddArray(peculiar);
    data->GetPointData()->AddArray(kind);
    data->GetPointData()->AddArray(wall);
    data->GetPointData()->AddArray(ids);
    data->GetPointData()->SetActiveScalars("radius");

    const std::string name = fmt::format("frame_{:05d}.vtp", f);
    write_vtp(dir / "snapshots" / name, data);
    entries.push_back({f, samples.time[k], samples.strain[k], "snapshots/" + name});
  }

  write_atomically(dir / "snapshots.pvd", [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
        << "<!-- granular-analysis profiles " << GRANULAR_VERSION
        << ": particle snapshots; timestep = simulation time -->\n"
        << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "  <Collection>\n";
    for (const SnapshotEntry& entry : entries)
      out << fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                         entry.time, entry.file);
    out << "  </Collection>\n</VTKFile>\n";
  });
  return entries;
}

}  // namespace granular_analysis
