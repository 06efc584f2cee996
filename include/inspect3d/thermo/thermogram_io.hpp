#pragma once
// Thermograms on disk (docs/thermogram-format.md): a directory with `thermogram.json` and the
// frames as 16-bit PNGs or one float32 .npy cube; plus readers for the two public sets in
// ../shared/data/thermography (MAT v5 cube, pyThermoNDT HDF5). Every reader validates what it
// returns (thermo::validate) and throws InputError naming the file and the field.
#include <filesystem>
#include <string>

#include "inspect3d/core/image.hpp"
#include "inspect3d/thermo/thermogram.hpp"

namespace inspect3d::thermo {

inline constexpr const char kManifestName[] = "thermogram.json";

enum class FrameStorage {
  Npy,    ///< frames.npy, float32, shape (frames, height, width): exact
  Png16,  ///< frame_00000.png ...: value = offset + scale * DN (exact for integer counts)
};

struct ThermogramWriteParams {
  FrameStorage storage = FrameStorage::Npy;
};

/// Writes `t` (validated first) as a thermogram directory, atomically
/// (write_directory_atomically: the output-path policy of core/atomic_file.hpp applies).
void write_thermogram(const std::filesystem::path& dir, const Thermogram& t,
                      const ThermogramWriteParams& params = {});

/// Reads a thermogram directory (the manifest and its frames).
[[nodiscard]] Thermogram read_thermogram_dir(const std::filesystem::path& dir);

/// The MAT v5 cube of the Kretzmann thermographic GUI (../shared/data README §6a): variables
/// `a` (rows x cols x frames, double), `c` (frame rate, Hz), `d` (frames). Frame k at k / c s.
/// Step heating on for the whole record from t = 0; unit K (as the value range suggests; the
/// source does not state it).
[[nodiscard]] Thermogram read_mat_thermogram(const std::filesystem::path& path);

/// A pyThermoNDT HDF5 file (README §6b) with its ground truth when present.
struct PyThermoNdtFile {
  Thermogram thermogram;  ///< kelvin (LookUpTable applied), times from DomainValues
  ImageU8 defect_mask;    ///< /GroundTruth/DefectMask (0 sound, > 0 defect), empty if absent
  nlohmann::json simulation_parameters;  ///< /MetaData SimulationParameter decoded, null if none
};
[[nodiscard]] PyThermoNdtFile read_pythermondt(const std::filesystem::path& path);

/// By kind: a directory (thermogram.json), `.mat`, or `.hdf5` / `.h5`.
[[nodiscard]] Thermogram read_thermogram(const std::filesystem::path& path);

}  // namespace inspect3d::thermo
