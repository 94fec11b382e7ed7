#include "sq/stereo/stereo_calibration.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "sq/io/file_io.h"
#include "stereo_cv.h"

namespace sq {
namespace {

// All numbers in `text`, whatever separates them ("[ 1 0 2 ; 0 1 3 ]", "1, 2, 3").
std::vector<double> NumbersIn(std::string text, bool* all_numeric) {
  for (char& c : text)
    if (c == '[' || c == ']' || c == ';' || c == ',') c = ' ';
  std::istringstream in(text);
  std::vector<double> numbers;
  std::string token;
  *all_numeric = true;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
      *all_numeric = false;
      continue;
    }
    numbers.push_back(v);
  }
  return numbers;
}

Status CheckCameraMatrix(const Matrix3d& k, const std::string& where) {
  if (!(k(0, 0) > 0 && k(1, 1) > 0) || !k.allFinite())
    return InvalidInput(where + ": expected a camera matrix with positive focal lengths");
  return Status::Ok();
}

// Middlebury calib.txt: "key=value" lines with irregular spaces around keys, '=' and values.
Expected<StereoCalibration> ParseMiddlebury(const std::string& text, const std::string& name) {
  std::map<std::string, std::string> fields;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return std::string();
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
  };
  while (std::getline(lines, line)) {
    ++line_number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      return InvalidInput(name + ": line " + std::to_string(line_number) + ": expected 'key=value'");
    fields[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  auto numbers = [&](const char* key, std::size_t count) -> Expected<std::vector<double>> {
    const auto it = fields.find(key);
    if (it == fields.end()) return InvalidInput(name + ": missing field '" + key + "'");
    bool all_numeric = true;
    std::vector<double> v = NumbersIn(it->second, &all_numeric);
    if (!all_numeric || v.size() != count)
      return InvalidInput(name + ": field '" + key + "': expected " + std::to_string(count) + " number" +
                          (count > 1 ? "s" : "") + ", got '" + it->second + "'");
    return v;
  };
  StereoCalibration c;
  c.rectified = true;
  Expected<std::vector<double>> cam0 = numbers("cam0", 9);
  if (!cam0.ok()) return cam0.status();
  Expected<std::vector<double>> cam1 = numbers("cam1", 9);
  if (!cam1.ok()) return cam1.status();
  Expected<std::vector<double>> doffs = numbers("doffs", 1);
  if (!doffs.ok()) return doffs.status();
  Expected<std::vector<double>> baseline = numbers("baseline", 1);
  if (!baseline.ok()) return baseline.status();
  c.focal_px = (*cam0)[0];
  c.cx_px = (*cam0)[2];
  c.cy_px = (*cam0)[5];
  c.doffs_px = (*doffs)[0];
  c.baseline_m = (*baseline)[0] * 1e-3;  // Middlebury gives millimetres
  if (!(c.focal_px > 0)) return InvalidInput(name + ": field 'cam0': focal length must be positive");
  if (!(c.baseline_m > 0)) return InvalidInput(name + ": field 'baseline': must be positive");
  for (const char* key : {"width", "height", "ndisp"}) {
    if (!fields.count(key)) continue;  // optional
    Expected<std::vector<double>> v = numbers(key, 1);
    if (!v.ok()) return v.status();
    const double x = (*v)[0];
    if (!(x >= 0 && x < 1e6 && x == std::floor(x)))
      return InvalidInput(name + ": field '" + key + "': expected a non-negative integer");
    (key == std::string("width") ? c.width : key == std::string("height") ? c.height : c.num_disparities_hint) = int(x);
  }
  return c;
}

// Reads a numeric FileStorage node as a rows x cols double matrix; kInvalidInput naming the field.
Expected<cv::Mat> MatrixField(const cv::FileStorage& fs, const char* key, int rows, int cols,
                              const std::string& name) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return InvalidInput(name + ": missing field '" + key + "'");
  cv::Mat m;
  try {
    if (node.isSeq()) {
      // A plain list of numbers ("D1: [ 0.1, 0, 0, 0, 0 ]") is accepted as a row.
      std::vector<double> values;
      for (const cv::FileNode& item : node) {
        if (!item.isReal() && !item.isInt())
          return InvalidInput(name + ": field '" + key + "': expected numbers");
        values.push_back(double(item));
      }
      m = cv::Mat(values, true).reshape(1, 1);
    } else {
      node >> m;
    }
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty() || m.channels() != 1)
    return InvalidInput(name + ": field '" + key + "': expected an opencv-matrix");
  m.convertTo(m, CV_64F);
  if (rows > 0 && cols > 0 && m.total() == std::size_t(rows) * cols) m = m.reshape(1, rows);
  if ((rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols))
    return InvalidInput(name + ": field '" + key + "': expected a " + std::to_string(rows) + "x" +
                        std::to_string(cols) + " matrix, got " + std::to_string(m.rows) + "x" +
                        std::to_string(m.cols));
  if (!cv::checkRange(m)) return InvalidInput(name + ": field '" + key + "': holds a non-finite number");
  return m;
}

Expected<std::vector<double>> DistortionField(const cv::FileStorage& fs, const char* key,
                                              const std::string& name) {
  Expected<cv::Mat> m = MatrixField(fs, key, 0, 0, name);
  if (!m.ok()) return m.status();
  const std::size_t n = m->total();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return InvalidInput(name + ": field '" + key + "': expected 4, 5, 8, 12 or 14 distortion coefficients, got " +
                        std::to_string(n));
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = m->at<double>(int(i));
  return d;
}

// The 1-based line of byte `at`, for messages.
long LineOf(const std::string& text, std::size_t at) {
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// cv::FileStorage allocates an "!!opencv-matrix" (YAML), <rows>/<cols> (XML) or "rows": (JSON) of
// whatever size the file states before reading its data: fuzzing found a file whose mangled row
// count asked for 80 GB (fuzz/crashes/calibration_huge_alloc.yml). Calibration matrices are at most
// 4 x 4, so every stated dimension must be a plain decimal integer up to kMaxMatrixDimension.
constexpr long kMaxMatrixDimension = 1024;

Status CheckMatrixDimensions(const std::string& text, const std::string& name) {
  for (const char* key : {"rows", "cols"}) {
    const std::string k(key);
    for (std::size_t at = text.find(k); at != std::string::npos; at = text.find(k, at + k.size())) {
      if (at > 0 && text[at - 1] == '/') continue;  // an XML closing tag </rows>
      std::size_t i = at + k.size();
      while (i < text.size() && (text[i] == '"' || text[i] == ' ' || text[i] == '\t')) ++i;
      if (i >= text.size() || (text[i] != ':' && text[i] != '>')) continue;  // not a key
      ++i;
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      long value = 0;
      std::size_t digits = 0;
      for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) && digits < 8; ++i, ++digits)
        value = value * 10 + (text[i] - '0');
      // Only the number: OpenCV reads "<rows>3 32</rows>" as a sequence and allocates from it.
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      const bool ends = i >= text.size() || std::string("\r\n,<}#").find(text[i]) != std::string::npos;
      if (digits == 0 || !ends || value > kMaxMatrixDimension) {
        return InvalidInput(name + ": line " + std::to_string(LineOf(text, at)) + ": matrix '" + k +
                            "' must be a whole number from 0 to " + std::to_string(kMaxMatrixDimension));
      }
    }
  }
  return Status::Ok();
}

// cv::FileStorage's XML parser crashes (SEGV in libopencv_core) on truncated markup: fuzzing found
// a 16-byte file ending inside the <?xml ...?> declaration (fuzz/crashes/
// calibration_xml_truncated_declaration.xml). An XML calibration is refused unless its markup is
// well formed at the level of tags: every declaration, comment and tag closed, attribute values
// quoted, and elements properly nested. (No library here checks XML without also building a
// document; this is the structural subset OpenCV's own files use.)
Status CheckXmlStructure(const std::string& text, const std::string& name) {
  std::vector<std::string> open_elements;
  std::size_t elements = 0;
  auto fail = [&](std::size_t at, const std::string& what) {
    return InvalidInput(name + ": line " + std::to_string(LineOf(text, at)) + ": malformed XML: " + what);
  };
  for (std::size_t i = text.find('<'); i != std::string::npos; i = text.find('<', i)) {
    if (text.compare(i, 2, "<?") == 0 || text.compare(i, 4, "<!--") == 0) {
      const bool declaration = text[i + 1] == '?';
      const std::size_t end = text.find(declaration ? "?>" : "-->", i + 2);
      if (end == std::string::npos) return fail(i, declaration ? "unterminated <? ... ?>" : "unterminated comment");
      i = end + 2;
      continue;
    }
    std::size_t j = i + 1;
    const bool closing = j < text.size() && text[j] == '/';
    if (closing) ++j;
    const std::size_t name_begin = j;
    while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || std::strchr("_.:-", text[j]) != nullptr))
      ++j;
    if (j == name_begin || std::isdigit(static_cast<unsigned char>(text[name_begin])) || text[name_begin] == '-')
      return fail(i, "a tag without a name");
    const std::string tag = text.substr(name_begin, j - name_begin);
    char quote = 0;
    for (; j < text.size(); ++j) {
      if (quote != 0) {
        if (text[j] == quote) quote = 0;
      } else if (text[j] == '"' || text[j] == '\'') {
        quote = text[j];
      } else if (text[j] == '<') {
        return fail(j, "'<' inside the tag <" + tag + ">");
      } else if (text[j] == '>') {
        break;
      }
    }
    if (j >= text.size()) return fail(i, "unterminated tag <" + tag);
    const bool self_closing = text[j - 1] == '/' && !closing;
    if (closing) {
      if (open_elements.empty() || open_elements.back() != tag) return fail(i, "</" + tag + "> closes nothing open");
      open_elements.pop_back();
    } else if (!self_closing) {
      if (open_elements.size() >= 64) return fail(i, "elements nested deeper than 64");
      open_elements.push_back(tag);
      ++elements;
    }
    i = j + 1;
  }
  if (!open_elements.empty()) return fail(text.size(), "<" + open_elements.back() + "> is never closed");
  if (elements == 0) return fail(0, "no element");
  return Status::Ok();
}

Expected<StereoCalibration> ParseOpenCv(const std::string& text, const std::string& name) {
  // cv::FileStorage's parsers were not written for hostile input: fuzzing found a SEGV in
  // libopencv_core on an XML file with NUL bytes inside a tag within about 1,000 inputs. A
  // calibration file is text, so anything with a control character other than tab, CR and LF is
  // refused here, before OpenCV sees it.
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
      return InvalidInput(name + ": byte " + std::to_string(i) + " is a control character: not a text calibration file");
  }
  SQ_RETURN_IF_ERROR(CheckMatrixDimensions(text, name));
  if (const std::size_t first = text.find_first_not_of(" \t\r\n"); first != std::string::npos && text[first] == '<')
    SQ_RETURN_IF_ERROR(CheckXmlStructure(text, name));
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    return InvalidInput(name + ": not a readable OpenCV YAML/XML file: " + e.err);
  } catch (const std::exception& e) {
    // Fuzzing: the YAML parser also lets std::length_error out (fuzz/crashes/calibration_terminate.yml).
    return InvalidInput(name + ": not a readable OpenCV YAML/XML file: " + e.what());
  }
  if (!fs.isOpened()) return InvalidInput(name + ": not a readable OpenCV YAML/XML file");
  StereoCalibration c;
  for (const char* key : {"image_width", "width"})
    if (fs[key].isInt()) c.width = int(fs[key]);
  for (const char* key : {"image_height", "height"})
    if (fs[key].isInt()) c.height = int(fs[key]);
  if (c.width < 0 || c.height < 0) return InvalidInput(name + ": negative image size");

  const bool has_p = !fs["P1"].empty() || !fs["P2"].empty();
  const bool has_q = !fs["Q"].empty();
  const bool has_m = !fs["M1"].empty() || !fs["M2"].empty();
  if (has_m) {
    // An unrectified rig: the full model (M1 D1 M2 D2 R T), whatever else the file holds.
    Expected<cv::Mat> m1 = MatrixField(fs, "M1", 3, 3, name);
    if (!m1.ok()) return m1.status();
    Expected<std::vector<double>> d1 = DistortionField(fs, "D1", name);
    if (!d1.ok()) return d1.status();
    Expected<cv::Mat> m2 = MatrixField(fs, "M2", 3, 3, name);
    if (!m2.ok()) return m2.status();
    Expected<std::vector<double>> d2 = DistortionField(fs, "D2", name);
    if (!d2.ok()) return d2.status();
    Expected<cv::Mat> r = MatrixField(fs, "R", 3, 3, name);
    if (!r.ok()) return r.status();
    Expected<cv::Mat> t = MatrixField(fs, "T", 0, 0, name);
    if (!t.ok()) return t.status();
    if (t->total() != 3) return InvalidInput(name + ": field 'T': expected 3 numbers");
    c.K1 = internal::FromCv(*m1);
    c.K2 = internal::FromCv(*m2);
    SQ_RETURN_IF_ERROR(CheckCameraMatrix(c.K1, name + ": field 'M1'"));
    SQ_RETURN_IF_ERROR(CheckCameraMatrix(c.K2, name + ": field 'M2'"));
    c.D1 = *d1;
    c.D2 = *d2;
    c.R = internal::FromCv(*r);
    if (!IsRotation(c.R, 1e-4)) return InvalidInput(name + ": field 'R': not a rotation matrix");
    c.T = Vector3d(t->at<double>(0), t->at<double>(1), t->at<double>(2));
    if (!(c.T.norm() > 0)) return InvalidInput(name + ": field 'T': the baseline is zero");
  } else if (has_p) {
    Expected<cv::Mat> p1 = MatrixField(fs, "P1", 3, 4, name);
    if (!p1.ok()) return p1.status();
    Expected<cv::Mat> p2 = MatrixField(fs, "P2", 3, 4, name);
    if (!p2.ok()) return p2.status();
    c.rectified = true;
    c.focal_px = p1->at<double>(0, 0);
    c.cx_px = p1->at<double>(0, 2);
    c.cy_px = p1->at<double>(1, 2);
    // OpenCV: P2(0, 3) = Tx * f with Tx = -baseline for a horizontal rig.
    c.baseline_m = -p2->at<double>(0, 3) / p2->at<double>(0, 0);
    c.doffs_px = p2->at<double>(0, 2) - c.cx_px;
    if (!(c.focal_px > 0)) return InvalidInput(name + ": field 'P1': focal length must be positive");
    if (!(c.baseline_m > 0))
      return InvalidInput(name + ": field 'P2': expected a horizontal rig with the right camera at +x (P2[0][3] < 0)");
  } else if (has_q) {
    // Q = [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 1/B (cx' - cx)/B] (OpenCV's stereoRectify).
    Expected<cv::Mat> q = MatrixField(fs, "Q", 4, 4, name);
    if (!q.ok()) return q.status();
    c.rectified = true;
    c.focal_px = q->at<double>(2, 3);
    c.cx_px = -q->at<double>(0, 3);
    c.cy_px = -q->at<double>(1, 3);
    const double inv_b = q->at<double>(3, 2);
    if (!(c.focal_px > 0) || !(inv_b > 0))
      return InvalidInput(name + ": field 'Q': expected a horizontal rig (Q[2][3] = f > 0, Q[3][2] = 1/baseline > 0)");
    c.baseline_m = 1.0 / inv_b;
    c.doffs_px = q->at<double>(3, 3) / inv_b;
  } else {
    return InvalidInput(name + ": missing field 'M1' (expected M1 D1 M2 D2 R T, or P1 P2, or Q)");
  }

  if (!fs["output_from_left"].empty()) {
    Expected<cv::Mat> e = MatrixField(fs, "output_from_left", 4, 4, name);
    if (!e.ok()) return e.status();
    Matrix3d rot = internal::FromCv((*e)(cv::Rect(0, 0, 3, 3)).clone());
    if (!IsRotation(rot, 1e-4)) return InvalidInput(name + ": field 'output_from_left': not a rigid transform");
    c.output_from_left.linear() = NearestRotation(rot);
    c.output_from_left.translation() = Vector3d(e->at<double>(0, 3), e->at<double>(1, 3), e->at<double>(2, 3));
    c.output_frame = "output";
  }
  if (fs["output_frame"].isString()) c.output_frame = std::string(fs["output_frame"]);
  if (!fs["ndisp"].empty() && fs["ndisp"].isInt()) c.num_disparities_hint = std::max(0, int(fs["ndisp"]));
  return c;
}

}  // namespace

Expected<StereoCalibration> ParseStereoCalibration(const std::string& text, const std::string& name) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return InvalidInput(name + ": empty calibration file");
  if (text.compare(first, 5, "%YAML") == 0 || text.compare(first, 1, "<") == 0 ||
      text.find("opencv_storage") != std::string::npos || text.find("!!opencv-matrix") != std::string::npos)
    // cv::FileNode::operator[] asserts (throws) on a node that is not a map: fuzzing.
    try {
      return ParseOpenCv(text, name);
    } catch (const std::exception& e) {
      return InvalidInput(name + ": not a valid OpenCV calibration file: " + e.what());
    }
  if (text.find("cam0") != std::string::npos) return ParseMiddlebury(text, name);
  return InvalidInput(name + ": not a calibration file (expected OpenCV YAML/XML or Middlebury calib.txt)");
}

Expected<StereoCalibration> ReadStereoCalibration(const std::string& path) {
  Expected<std::string> text = ReadFileBytes(path, std::size_t(64) << 20);
  if (!text.ok()) return text.status();
  return ParseStereoCalibration(*text, DisplayName(path));
}

Expected<std::string> EncodeStereoCalibrationYaml(const StereoCalibration& c) {
  try {
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "image_width" << c.width << "image_height" << c.height;
    if (c.rectified) {
      const cv::Mat p1 = (cv::Mat_<double>(3, 4) << c.focal_px, 0, c.cx_px, 0, 0, c.focal_px, c.cy_px, 0, 0, 0, 1, 0);
      const double cx2 = c.cx_px + c.doffs_px;
      const cv::Mat p2 = (cv::Mat_<double>(3, 4) << c.focal_px, 0, cx2, -c.focal_px * c.baseline_m, 0, c.focal_px,
                          c.cy_px, 0, 0, 0, 1, 0);
      const cv::Mat q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -c.cx_px, 0, 1, 0, -c.cy_px, 0, 0, 0, c.focal_px, 0, 0,
                         1.0 / c.baseline_m, c.doffs_px / c.baseline_m);
      fs << "P1" << p1 << "P2" << p2 << "Q" << q;
    } else {
      fs << "M1" << cv::Mat(internal::ToCv(c.K1)) << "D1" << cv::Mat(c.D1).t();
      fs << "M2" << cv::Mat(internal::ToCv(c.K2)) << "D2" << cv::Mat(c.D2).t();
      fs << "R" << cv::Mat(internal::ToCv(c.R)) << "T" << (cv::Mat_<double>(3, 1) << c.T.x(), c.T.y(), c.T.z());
    }
    if (c.num_disparities_hint > 0) fs << "ndisp" << c.num_disparities_hint;
    if (!c.output_from_left.matrix().isIdentity(0.0)) {
      cv::Mat e(4, 4, CV_64F);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) e.at<double>(i, j) = c.output_from_left.matrix()(i, j);
      fs << "output_from_left" << e;
    }
    fs << "output_frame" << c.output_frame;
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Internal(std::string("encoding the calibration: ") + e.what());
  }
}

Expected<Isometry3d> ParseRigidTransform(const std::string& text, const std::string& name) {
  bool all_numeric = true;
  const std::vector<double> v = NumbersIn(text, &all_numeric);
  if (!all_numeric || (v.size() != 12 && v.size() != 16))
    return InvalidInput(name + ": expected 12 or 16 numbers (a row-major [R | t] or 4x4 matrix), got " +
                        std::to_string(v.size()) + (all_numeric ? "" : " and non-numeric text"));
  Matrix3d rot;
  Vector3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rot(i, j) = v[i * 4 + j];
    t(i) = v[i * 4 + 3];
  }
  if (v.size() == 16 && (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1))
    return InvalidInput(name + ": the last row of a 4x4 transform must be 0 0 0 1");
  if (!IsRotation(rot, 1e-4)) return InvalidInput(name + ": the 3x3 block is not a rotation matrix");
  Isometry3d out = Isometry3d::Identity();
  out.linear() = NearestRotation(rot);
  out.translation() = t;
  return out;
}

}  // namespace sq
