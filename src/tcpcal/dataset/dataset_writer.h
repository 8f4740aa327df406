// Puts a SimulatedDataset on disk in the tcpcal dataset folder format (docs/formats.md, which
// is the reference for every file, column, unit and convention; the image dataset reader reads the
// same folders). A folder holds exactly:
//   dataset.json       the manifest (dataset_manifest.h): format, version, pose format, targets,
//   ids rig.yaml           the stereo rig, OpenCV FileStorage keys (SaveStereoRig) poses.csv
//   id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind: the controller-reported
//                      base_from_flange, ABB convention (q1 = w, canonical w >= 0)
//   observations.csv   id,u_left,v_left,u_right,v_right: exact projections of the true TCP
//   truth.json         the ground truth: tool, sensor_from_base, true flange poses, joints,
//                      robot errors, noise settings, seed
//   left/<id>.png, right/<id>.png   8-bit grey images
// Numbers in the CSV files have 12 decimals (re-reading is exact to 5e-13); JSON numbers are
// printed with 17 significant digits (exact). Nothing depends on the clock or the machine, so
// the same dataset gives the same bytes.
#pragma once

#include <filesystem>
#include <string>

#include "tcpcal/dataset/dataset_manifest.h"
#include "tcpcal/sim/simulation.h"

namespace tcpcal {

// The contents of each text file, for tests and for writers that put them elsewhere.
std::string FormatPosesCsv(const SimulatedDataset& dataset);
std::string FormatObservationsCsv(const SimulatedDataset& dataset);
std::string FormatTruthJson(const SimulatedDataset& dataset);
std::string FormatDatasetJson(const SimulatedDataset& dataset);

// Writes the folder. `dir` is created when missing; an existing non-empty `dir` must hold a
// previous tcpcal dataset (a dataset.json whose format is kDatasetFormatName) and nothing but
// the files listed above and tcpcal's own outputs (IsTcpcalOutput: a calibration's tool.json,
// report.html, cell.json or history written into the folder, which are kept as they are): its
// dataset files are replaced and images of ids no longer present removed. Every file is written
// atomically (WriteFileAtomically); dataset.json is written last. Throws InputError naming the
// folder or file: not a folder, not empty and not a tcpcal dataset, a foreign file inside, or an
// I/O failure. CHECKs that every pose has both images (render_images was on).
void WriteDataset(const SimulatedDataset& dataset, const std::filesystem::path& dir);

// A file tcpcal wrote as an output (recognised by its contents, whatever its name): JSON with a
// `tcpcal_version` key (tool.json) or a `format` "tcpcal-..." other than the dataset's
// (cell.json); HTML with tcpcal's generator tag (the reports); an SQLite database whose name
// contains "tcpcal" (the history).
bool IsTcpcalOutput(const std::filesystem::path& path);

}  // namespace tcpcal
