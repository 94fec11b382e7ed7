// Reading stereo calibrations: Middlebury calib.txt, OpenCV YAML and XML (M1 D1 M2 D2 R T, P1 P2,
// Q), malformed files naming the field, and the rigid transform parser for --extrinsics.
#include <gtest/gtest.h>

#include "sq/stereo/stereo_calibration.h"
#include "sq/stereo/stereo_evaluation.h"
#include "test_support.h"

namespace sq::stereo_calibration_test {
namespace {

// Irregular whitespace as in ../shared/data: spaces before keys, after '=', trailing, none.
const char* kMiddlebury =
    "cam0=[ 1038.018 0 322.037 ; 0 1038.018 243.393 ; 0 0 1 ] \n"
    "cam1=[ 1038.018 0 375.308 ; 0 1038.018 243.393 ; 0 0 1 ]\n"
    " doffs= 53.271 \n"
    "baseline= 176.252\r\n"
    " width= 718\n"
    "height= 496\n"
    " ndisp= 73\n"
    " isint=0\n"
    " vmin= 8 \n";

TEST(StereoCalibration, MiddleburyWithIrregularWhitespace) {
  Expected<StereoCalibration> c = ParseStereoCalibration(kMiddlebury, "calib.txt");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_TRUE(c->rectified);
  EXPECT_DOUBLE_EQ(c->focal_px, 1038.018);
  EXPECT_DOUBLE_EQ(c->cx_px, 322.037);
  EXPECT_DOUBLE_EQ(c->cy_px, 243.393);
  EXPECT_DOUBLE_EQ(c->doffs_px, 53.271);
  EXPECT_DOUBLE_EQ(c->baseline_m, 0.176252);  // millimetres in the file
  EXPECT_EQ(c->width, 718);
  EXPECT_EQ(c->height, 496);
  EXPECT_EQ(c->num_disparities_hint, 73);
}

TEST(StereoCalibration, MalformedMiddleburyNamesTheField) {
  std::string text = kMiddlebury;
  std::string no_baseline = text;
  no_baseline.erase(no_baseline.find("baseline"), no_baseline.find("\r\n") + 2 - no_baseline.find("baseline"));
  Expected<StereoCalibration> c = ParseStereoCalibration(no_baseline, "calib.txt");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(c.status().message(), "calib.txt: missing field 'baseline'");

  std::string short_cam = text;
  short_cam.replace(short_cam.find(" 0 0 1 ] \n"), 9, " 0 0 ] \n");
  c = ParseStereoCalibration(short_cam, "calib.txt");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("field 'cam0': expected 9 numbers"), std::string::npos) << c.status().message();

  c = ParseStereoCalibration("cam0=[ 1 0 0 ; 0 1 0 ; 0 0 1 ]\ncam1=[ 1 0 0 ; 0 1 0 ; 0 0 1 ]\ndoffs=x\nbaseline=1\n", "c.txt");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("field 'doffs'"), std::string::npos) << c.status().message();

  c = ParseStereoCalibration("hello world\n", "c.txt");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput);
  c = ParseStereoCalibration("", "c.txt");
  ASSERT_FALSE(c.ok());
}

StereoCalibration UnrectifiedRig() {
  StereoCalibration c;
  c.width = 640;
  c.height = 480;
  c.K1 << 534.8, 0, 335.7, 0, 534.8, 240.7, 0, 0, 1;
  c.K2 << 534.8, 0, 334.6, 0, 534.8, 242.1, 0, 0, 1;
  c.D1 = {0.29, -1.03, 0, 0, 0};
  c.D2 = {-0.17, -0.11, 0.001, -0.002, 0.3};
  c.R = RotationFromRpy(Vector3d(0.01, -0.02, 0.005));
  c.T = Vector3d(-0.083, 0.001, 0.002);
  return c;
}

TEST(StereoCalibration, OpenCvYamlRoundTripUnrectified) {
  StereoCalibration c = UnrectifiedRig();
  c.output_from_left.translation() = Vector3d(0.1, 0.2, 0.3);
  c.output_from_left.linear() = RotationFromRpy(Vector3d(0.3, 0.2, 0.1));
  c.output_frame = "root";
  Expected<std::string> yaml = EncodeStereoCalibrationYaml(c);
  ASSERT_TRUE(yaml.ok());
  EXPECT_EQ(yaml->rfind("%YAML", 0), 0u);
  Expected<StereoCalibration> back = ParseStereoCalibration(*yaml, "calib.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_FALSE(back->rectified);
  EXPECT_EQ(back->width, 640);
  EXPECT_TRUE(back->K1.isApprox(c.K1, 1e-12));
  EXPECT_TRUE(back->K2.isApprox(c.K2, 1e-12));
  EXPECT_EQ(back->D2, c.D2);
  EXPECT_TRUE(back->R.isApprox(c.R, 1e-12));
  EXPECT_TRUE(back->T.isApprox(c.T, 1e-12));
  EXPECT_TRUE(back->output_from_left.isApprox(c.output_from_left, 1e-9));
  EXPECT_EQ(back->output_frame, "root");
}

TEST(StereoCalibration, OpenCvYamlRectifiedP1P2AndQ) {
  StereoCalibration c;
  c.rectified = true;
  c.focal_px = 600;
  c.cx_px = 319.5;
  c.cy_px = 239.5;
  c.baseline_m = 0.07;
  c.doffs_px = 12.5;
  Expected<std::string> yaml = EncodeStereoCalibrationYaml(c);
  ASSERT_TRUE(yaml.ok());
  Expected<StereoCalibration> back = ParseStereoCalibration(*yaml, "rect.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(back->rectified);
  EXPECT_DOUBLE_EQ(back->focal_px, 600);
  EXPECT_NEAR(back->baseline_m, 0.07, 1e-12);
  EXPECT_NEAR(back->doffs_px, 12.5, 1e-12);
  // Q alone carries the same geometry.
  const std::string q_only =
      "%YAML:1.0\n---\nQ: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
      "   data: [ 1., 0., 0., -319.5, 0., 1., 0., -239.5, 0., 0., 0., 600., 0., 0., 14.285714285714286, "
      "178.57142857142858 ]\n";
  back = ParseStereoCalibration(q_only, "q.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_NEAR(back->baseline_m, 0.07, 1e-12);
  EXPECT_NEAR(back->doffs_px, 12.5, 1e-9);
  EXPECT_DOUBLE_EQ(back->cy_px, 239.5);
}

TEST(StereoCalibration, OpenCvXml) {
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<opencv_storage>\n"
      "<M1 type_id=\"opencv-matrix\"><rows>3</rows><cols>3</cols><dt>d</dt><data>500 0 320 0 500 240 0 0 1</data></M1>\n"
      "<D1 type_id=\"opencv-matrix\"><rows>1</rows><cols>5</cols><dt>d</dt><data>0 0 0 0 0</data></D1>\n"
      "<M2 type_id=\"opencv-matrix\"><rows>3</rows><cols>3</cols><dt>d</dt><data>510 0 321 0 510 241 0 0 1</data></M2>\n"
      "<D2 type_id=\"opencv-matrix\"><rows>1</rows><cols>4</cols><dt>d</dt><data>0.1 0 0 0</data></D2>\n"
      "<R type_id=\"opencv-matrix\"><rows>3</rows><cols>3</cols><dt>d</dt><data>1 0 0 0 1 0 0 0 1</data></R>\n"
      "<T type_id=\"opencv-matrix\"><rows>3</rows><cols>1</cols><dt>d</dt><data>-0.06 0 0</data></T>\n"
      "</opencv_storage>\n";
  Expected<StereoCalibration> c = ParseStereoCalibration(xml, "calib.xml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_DOUBLE_EQ(c->K2(0, 0), 510);
  EXPECT_EQ(c->D2.size(), 4u);
  EXPECT_DOUBLE_EQ(c->T.x(), -0.06);

  // A stated matrix size beyond any calibration matrix is refused before OpenCV allocates it
  // (fuzzing found a row count that asked for 80 GB).
  std::string huge = xml;
  huge.replace(huge.find("<rows>3</rows>"), 14, "<rows>3000000000</rows>");
  c = ParseStereoCalibration(huge, "calib.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("line 3: matrix 'rows'"), std::string::npos) << c.status().message();

  std::string no_t = xml;
  no_t.erase(no_t.find("<T "), no_t.find("</T>") + 5 - no_t.find("<T "));
  c = ParseStereoCalibration(no_t, "calib.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().message(), "calib.xml: missing field 'T'");

  std::string bad_r = xml;
  bad_r.replace(bad_r.find("1 0 0 0 1 0 0 0 1"), 17, "2 0 0 0 1 0 0 0 1");
  c = ParseStereoCalibration(bad_r, "calib.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("field 'R': not a rotation"), std::string::npos);

  std::string bad_d = xml;
  bad_d.replace(bad_d.find("<cols>5</cols>"), 14, "<cols>3</cols>");
  bad_d.replace(bad_d.find("<data>0 0 0 0 0</data>"), 22, "<data>0 0 0</data>");
  c = ParseStereoCalibration(bad_d, "calib.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("field 'D1'"), std::string::npos) << c.status().message();

  c = ParseStereoCalibration("<?xml version=\"1.0\"?>\n<opencv_storage>\n<M1>broken", "broken.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput);
}

TEST(StereoCalibration, RigidTransformText) {
  Expected<Isometry3d> t = ParseRigidTransform("[1 0 0 0.1; 0 1 0 0.2; 0 0 1 0.3]", "e.txt");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_TRUE(t->translation().isApprox(Vector3d(0.1, 0.2, 0.3)));
  t = ParseRigidTransform("0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n", "e.txt");
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->linear()(1, 0), 1.0, 1e-12);
  EXPECT_FALSE(ParseRigidTransform("1 0 0 0 1 0 0 0 1", "e.txt").ok());          // 9 numbers
  EXPECT_FALSE(ParseRigidTransform("2 0 0 0 0 1 0 0 0 0 1 0", "e.txt").ok());    // not a rotation
  EXPECT_FALSE(ParseRigidTransform("1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 2", "e.txt").ok());  // bad last row
}

TEST(StereoCalibration, PfmBottomUpLittleEndianWithInfinity) {
  const std::string dir = test::ScratchDir();
  // 2x2: file rows bottom-up, so the first stored row is the image's last.
  const float values[4] = {1.5f, 2.5f, std::numeric_limits<float>::infinity(), 4.0f};
  std::string bytes = "Pf\n2 2\n-1\n";
  bytes.append(reinterpret_cast<const char*>(values), sizeof values);  // x86: little-endian
  test::WriteText(dir + "/d.pfm", bytes);
  Expected<DisparityMap> d = ReadPfm(dir + "/d.pfm");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->at(0, 1), 1.5f);
  EXPECT_EQ(d->at(1, 1), 2.5f);
  EXPECT_TRUE(std::isnan(d->at(0, 0)));
  EXPECT_EQ(d->at(1, 0), 4.0f);
  test::WriteText(dir + "/short.pfm", "Pf\n2 2\n-1\n1234");
  Expected<DisparityMap> bad = ReadPfm(dir + "/short.pfm");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("truncated"), std::string::npos);
}

TEST(StereoCalibration, SharedDataFiles) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string data = test::SharedDataDir();
  for (const char* pair : {"Adirondack", "Recycle", "Playtable", "ArtL"}) {
    Expected<StereoCalibration> c =
        ReadStereoCalibration(data + "/middlebury/MiddEval3-trainingQ/" + pair + "/calib.txt");
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_TRUE(c->rectified);
    EXPECT_GT(c->baseline_m, 0.1);
    EXPECT_LT(c->baseline_m, 0.3);
    EXPECT_GT(c->width, 300);
  }
  // OpenCV's sample intrinsics.yml has M1 D1 M2 D2 but no R and T.
  Expected<StereoCalibration> c = ReadStereoCalibration(data + "/opencv/intrinsics.yml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("missing field 'R'"), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace sq::stereo_calibration_test

namespace sq::stereo_calibration_test {
namespace {

// Found by fuzzing: NUL bytes inside an XML tag crashed cv::FileStorage; they are refused first.
TEST(StereoCalibrationHostile, ControlBytesAreRefusedBeforeOpenCvParses) {
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<M1 type_id=";
  xml += std::string(7, '\0');
  xml += "\x04matrix\"><rows>3</rows></M1>\n</opencv_storage>\n";
  auto c = ParseStereoCalibration(xml, "hostile.xml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(c.status().message().find("hostile.xml"), std::string::npos);
}

// Every input the calibration fuzzer found crashing (fuzz/crashes/calibration_*) must be a clean
// invalid-input error naming the file, not an abort or an unbounded allocation.
TEST(StereoCalibration, FuzzCrashInputsAreCleanErrors) {
  const std::string dir = std::string(SQ_SOURCE_DIR) + "/fuzz/crashes/";
  for (const char* file : {"calibration_huge_alloc.yml", "calibration_not_a_map.yml", "calibration_terminate.yml",
                           "calibration_xml_truncated_declaration.xml", "calibration_rows_sequence.xml"}) {
    const std::string text = test::ReadText(dir + file);
    ASSERT_FALSE(text.empty()) << file;
    Expected<StereoCalibration> c = ParseStereoCalibration(text, file);
    ASSERT_FALSE(c.ok()) << file;
    EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput) << file;
    EXPECT_NE(c.status().message().find(file), std::string::npos) << c.status().message();
  }
}

}  // namespace
}  // namespace sq::stereo_calibration_test
