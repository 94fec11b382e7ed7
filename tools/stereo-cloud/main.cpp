// stereo-cloud: a calibrated stereo pair to an organized metric point cloud (PCD), a stereo
// calibration from chessboard pairs, an accuracy evaluation on Middlebury pairs, or a synthetic pair.
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "cli.h"
#include "sq/io/cloud_io.h"
#include "sq/io/file_io.h"
#include "sq/stereo/stereo_chessboard.h"
#include "sq/stereo/stereo_cloud.h"
#include "sq/stereo/stereo_evaluation.h"
#include "sq/stereo/stereo_synthetic.h"
#include "tool_io.h"

namespace {

using namespace sq;
using namespace sq::cli;

// Exit code for a final step: 0 when it succeeded, else the failure's (printed).
int Finish(const Status& status) { return status.ok() ? kExitOk : Fail(status); }

std::string Percent(double share) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * share << " %";
  return s.str();
}

int Calibrate(const std::vector<std::string>& images, const std::string& board, double square_m,
              const std::string& output) {
  ChessboardOptions o;
  o.square_m = square_m;
  if (std::sscanf(board.c_str(), "%dx%d", &o.corners_x, &o.corners_y) != 2)
    return Fail(InvalidArgument("--board: expected COLSxROWS inner corners, e.g. 9x6, got '" + board + "'"));
  if (images.empty() || images.size() % 2 != 0)
    return Fail(InvalidArgument("--calibrate needs LEFT... RIGHT... (as many right images as left ones)"));
  const std::size_t n = images.size() / 2;
  const std::vector<std::string> left(images.begin(), images.begin() + n), right(images.begin() + n, images.end());
  Expected<StereoCalibrationRun> run = CalibrateStereoFromChessboards(left, right, o);
  if (!run.ok()) return Fail(run.status());
  Info("calibrated from " + std::to_string(run->pairs) + " pairs: RMS reprojection error " +
       std::to_string(run->rms_px) + " px (left alone " + std::to_string(run->left_rms_px) + ", right alone " +
       std::to_string(run->right_rms_px) + "), baseline " + std::to_string(run->calibration.T.norm()) + " m");
  Expected<std::string> yaml = EncodeStereoCalibrationYaml(run->calibration);
  if (!yaml.ok()) return Fail(yaml.status());
  return Finish(WriteFileAtomically(output, *yaml));
}

int Evaluate(const std::vector<std::string>& folders, const StereoCloudOptions& options, const std::string& output) {
  if (folders.empty()) return Fail(InvalidArgument("--evaluate needs Middlebury pair folders"));
  nlohmann::json all = nlohmann::json::array();
  for (const std::string& folder : folders) {
    Expected<MiddleburyEvaluation> e = EvaluateMiddleburyPair(folder, options);
    if (!e.ok()) return Fail(e.status());
    std::ostringstream line;
    line << std::left << std::setw(12) << e->name << " non-occluded " << e->nonoccluded_pixels << "  reconstructed "
         << Percent(e->reconstructed_share) << "  within 2 px " << Percent(e->within_2px_share)
         << "  median relative depth error " << std::setprecision(3) << std::fixed
         << 100.0 * e->median_relative_depth_error << " %  (" << std::setprecision(0) << e->time_ms << " ms)";
    Info(line.str());
    all.push_back(e->ToJson());
  }
  return Finish(WriteFileAtomically(output, all.dump(2) + "\n"));
}

int MakeSynthetic(const std::string& dir, double yaw_rad) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Fail(IoError(dir + ": cannot create the directory: " + error.message()));
  SyntheticStereoOptions o;
  o.right_yaw_rad = yaw_rad;
  const SyntheticStereoPair pair = RenderSyntheticStereoPair(o);
  Expected<std::string> yaml = EncodeStereoCalibrationYaml(pair.calibration);
  if (!yaml.ok()) return Fail(yaml.status());
  // The table frame (z up, table z = 0) as an --extrinsics file, and the object's true shape.
  std::ostringstream extrinsics;
  extrinsics << std::setprecision(17);
  const Eigen::Matrix4d world_from_left = pair.scene.world_from_left.matrix();
  for (int i = 0; i < 3; ++i)
    extrinsics << world_from_left(i, 0) << " " << world_from_left(i, 1) << " " << world_from_left(i, 2) << " "
               << world_from_left(i, 3) << "\n";
  const nlohmann::json truth = {
      {"frame", "world (table z = 0, z up)"},
      {"object", {{"shape", "ellipsoid"},
                  {"center", {pair.scene.object_center_world.x(), pair.scene.object_center_world.y(),
                              pair.scene.object_center_world.z()}},
                  {"semi_axes", {pair.scene.object_semi_axes_m.x(), pair.scene.object_semi_axes_m.y(),
                                 pair.scene.object_semi_axes_m.z()}}}},
      {"plane", {0.0, 0.0, 1.0, 0.0}}};
  for (const Status& s : {WriteImagePng(pair.left, dir + "/left.png"), WriteImagePng(pair.right, dir + "/right.png"),
                          WriteImagePng(pair.object_mask, dir + "/mask.png"),
                          WriteFileAtomically(dir + "/calib.yaml", *yaml),
                          WriteFileAtomically(dir + "/world_from_left.txt", extrinsics.str()),
                          WriteFileAtomically(dir + "/truth.json", truth.dump(2) + "\n")})
    if (!s.ok()) return Fail(s);
  Info("wrote " + dir + "/{left,right,mask}.png, calib.yaml, world_from_left.txt (for --extrinsics) and truth.json");
  return kExitOk;
}

std::string FormatMetres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", m);
  return buf;
}

int Body(int argc, char** argv) {
  std::string calib_path, extrinsics_path, mask_path, frame = "left_camera_optical", output = "-", board = "9x6";
  std::string synthetic_dir;
  double square_m = 0.025, synthetic_yaw_deg = 0.0;
  bool calibrate = false, evaluate = false, no_pad = false, no_fill = false;
  std::vector<double> roi;
  StereoCloudOptions o;
  OptionTable t({"stereo-cloud", "--calib FILE [options] LEFT RIGHT",
                 "Computes an organized point cloud (PCD, x y z rgb, NaN where there is no depth) from a stereo pair: "
                 "unrectified pairs are rectified first, then matched by OpenCV's semi-global matching with left "
                 "padding, hole filling and disparity smoothing. The cloud is in the left camera's optical frame "
                 "(x right, y down, z forward, metres) unless --extrinsics or the calibration gives another frame. "
                 "Calibrations: OpenCV YAML/XML (M1 D1 M2 D2 R T, or P1 P2, or Q) or Middlebury calib.txt. "
                 "Other modes: --calibrate (chessboard pairs to a calibration), --evaluate (accuracy on Middlebury "
                 "pair folders), --make-synthetic DIR (a rendered pair with its calibration).",
                 "stereo-cloud --calib calib.yaml left.png right.png -o scene.pcd\n"
                 "stereo-cloud --calib calib.yaml --mask mask.png --max-depth 1.5 left.png right.png | sq-filter | sq-fit\n"
                 "stereo-cloud --calibrate --board 9x6 --square 0.025 left*.jpg right*.jpg -o calib.yaml\n"
                 "stereo-cloud --evaluate MiddEval3-trainingQ/Adirondack MiddEval3-trainingQ/ArtL -o eval.json\n"
                 "stereo-cloud --make-synthetic demo && stereo-cloud --calib demo/calib.yaml demo/left.png demo/right.png -o demo/scene.pcd"});
  t.String("calib", 'c', "FILE", "stereo calibration (OpenCV YAML/XML or Middlebury calib.txt)", &calib_path);
  t.String("extrinsics", 'e', "FILE", "output_from_left transform: 12 or 16 numbers, row-major [R | t] or 4x4 (overrides the calibration's)", &extrinsics_path);
  t.String("frame", 0, "NAME", "frame name written with --extrinsics", &frame);
  t.String("mask", 'm', "FILE", "grey image of the left camera's size: pixels that are 0 get no point", &mask_path);
  t.Doubles("roi", 0, "X,Y,W,H", "keep only this rectangle of the rectified left image [px]; none = the whole image", 4, &roi);
  t.Double("min-depth", 0, "M", "nearest depth kept [m]; also bounds the disparity search when no hint is given", &o.min_depth_m, 0.0);
  t.Double("max-depth", 0, "M", "farthest depth kept [m]; 0 = where one pixel of disparity changes the depth by "
           "--max-depth-step of itself (f B step / 1 px)", &o.max_depth_m, 0.0);
  t.Double("max-depth-step", 0, "FRACTION", "with --max-depth 0: the largest relative depth change per disparity "
           "pixel kept, 0..1 (0.1: disparities of at least 10 px)", &o.max_depth_step, 1e-6, 1.0);
  t.Int("num-disparities", 'n', "N", "disparity search range [px], rounded up to 16; 0 = calibration's ndisp, else from --min-depth, else 128", &o.match.num_disparities, 0, 1024);
  t.Int("min-disparity", 0, "PX", "smallest disparity searched [px]", &o.match.min_disparity, -1024, 1024);
  t.Int("block-size", 0, "PX", "SGBM block side [px], odd", &o.match.block_size, 1, 11);
  t.Int("p1", 0, "N", "SGBM penalty for 1 px disparity changes; 0 = 4*channels*block^2", &o.match.p1, 0);
  t.Int("p2", 0, "N", "SGBM penalty for larger disparity changes; 0 = 32*channels*block^2", &o.match.p2, 0);
  t.Int("uniqueness", 0, "PCT", "SGBM uniqueness margin [%]", &o.match.uniqueness_ratio, 0, 100);
  t.Int("pre-filter-cap", 0, "N", "SGBM prefilter clipping, 1..63", &o.match.pre_filter_cap, 1, 63);
  t.Int("speckle-window", 0, "PX", "speckle filter region size [px]; 0 disables", &o.match.speckle_window, 0);
  t.Int("speckle-range", 0, "PX", "speckle filter disparity variation [px]", &o.match.speckle_range, 0);
  t.Int("smooth-radius", 0, "PX", "disparity smoothing window radius [px]; 0 disables", &o.match.smooth_radius_px, 0, 15);
  t.Double("smooth-sigma", 0, "PX", "disparity smoothing range scale [px]", &o.match.smooth_sigma_px, 1e-3);
  t.Flag("no-pad", 0, "do not pad the images on the left (the leftmost N columns then get no depth)", &no_pad);
  t.Flag("no-fill", 0, "do not fill rejected pixels from their background neighbour (more holes, no guessed points)", &no_fill);
  t.Flag("calibrate", 0, "calibrate from chessboard pairs: positional LEFT... RIGHT..., writes a calibration YAML", &calibrate);
  t.String("board", 0, "COLSxROWS", "chessboard inner corners for --calibrate", &board);
  t.Double("square", 0, "M", "chessboard square side [m] for --calibrate", &square_m, 1e-6);
  t.Flag("evaluate", 0, "evaluate against Middlebury ground truth: positional pair folders, writes JSON", &evaluate);
  t.String("make-synthetic", 0, "DIR", "render the synthetic pair into DIR (left.png right.png mask.png calib.yaml world_from_left.txt truth.json)", &synthetic_dir);
  t.Double("synthetic-yaw", 0, "DEG", "toe-in of the synthetic right camera [deg]; non-zero makes the pair unrectified", &synthetic_yaw_deg, -10, 10);
  t.Output(&output);
  std::string format = "auto";
  AddCloudFormatOption(&t, &format);
  OptionTable::Outcome parsed = t.Parse(argc, argv, std::size_t(1) << 20);
  if (parsed.exit_now) return parsed.exit_code;
  const std::vector<std::string>& args = parsed.positional;
  o.match.pad_left = !no_pad;
  o.match.fill_holes = !no_fill;
  if (!roi.empty()) {
    for (int i = 0; i < 4; ++i) o.roi[i] = int(roi[i]);
  }
  if (Status valid = ValidateStereoCloudOptions(o); !valid.ok()) {
    Fail(valid);
    return kExitUsage;
  }

  if (!synthetic_dir.empty()) return MakeSynthetic(synthetic_dir, synthetic_yaw_deg * M_PI / 180.0);
  if (calibrate) return Calibrate(args, board, square_m, output);
  if (evaluate) return Evaluate(args, o, output);

  if (calib_path.empty()) return Fail(InvalidArgument("--calib FILE is required (see --help)"));
  if (args.size() != 2) return Fail(InvalidArgument("expected LEFT and RIGHT images (see --help)"));
  Expected<StereoCalibration> calib = ReadStereoCalibration(calib_path);
  if (!calib.ok()) return Fail(calib.status());
  if (!extrinsics_path.empty()) {
    Expected<std::string> text = ReadFileBytes(extrinsics_path, 1 << 20);
    if (!text.ok()) return Fail(text.status());
    Expected<Isometry3d> e = ParseRigidTransform(*text, DisplayName(extrinsics_path));
    if (!e.ok()) return Fail(e.status());
    o.override_output_transform = true;
    o.output_from_left = *e;
    o.output_frame = frame;
  }
  Expected<Image> left = ReadImage(args[0]);
  if (!left.ok()) return Fail(left.status());
  Expected<Image> right = ReadImage(args[1]);
  if (!right.ok()) return Fail(right.status());
  Image mask;
  if (!mask_path.empty()) {
    Expected<Image> m = ReadImage(mask_path, /*grey=*/true);
    if (!m.ok()) return Fail(m.status());
    mask = std::move(*m);
    if (mask.width != left->width || mask.height != left->height)
      return Fail(InvalidInput(DisplayName(mask_path) + ": the mask is " + std::to_string(mask.width) + "x" +
                               std::to_string(mask.height) + ", the left image " + std::to_string(left->width) + "x" +
                               std::to_string(left->height)));
  }
  if (left->width != right->width || left->height != right->height)
    return Fail(InvalidInput(DisplayName(args[1]) + ": the right image is " + std::to_string(right->width) + "x" +
                             std::to_string(right->height) + " but the left image " + DisplayName(args[0]) + " is " +
                             std::to_string(left->width) + "x" + std::to_string(left->height)));
  Expected<StereoCloudResult> r = ComputeStereoCloud(*calib, *left, *right, mask, o);
  if (!r.ok()) return Fail(r.status().WithContext(DisplayName(calib_path)));
  Info(std::to_string(r->finite_points) + " of " + std::to_string(r->cloud.size()) + " points with depth (" +
       std::to_string(r->cloud.width) + "x" + std::to_string(r->cloud.height) + ", frame " + r->cloud.frame +
       "), disparities 0.." + std::to_string(r->num_disparities) + ", depth up to " + FormatMetres(r->max_depth_m) +
       " m, " + std::to_string(r->filled_pixels) + " filled; rectify " + std::to_string(int(r->rectify_ms)) + " ms, match " + std::to_string(int(r->match_ms)) +
       " ms, cloud " + std::to_string(int(r->cloud_ms)) + " ms");
  return Finish(WriteCloud(r->cloud, output, OutputCloudFormat(format, output)));
}

}  // namespace

int main(int argc, char** argv) {
  return RunTool("stereo-cloud", [&] { return Body(argc, argv); });
}
