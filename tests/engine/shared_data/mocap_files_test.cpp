// Every motion file of ../shared/data/mocap: parses, frame counts match MANIFEST.csv, heights
// are plausible in metres, true frame rates and known glitches are found, and ASF/AMC gives the
// same joint positions as the converted BVH of the same HDM05 clip.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "engine/io/csv_table.h"
#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"
#include "engine/motion/asf_amc_reader.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/frame_rate_table.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;

struct ManifestRow {
  std::map<std::string, std::string> fields;
};

// file (without .gz) -> row, for one dataset folder.
std::map<std::string, ManifestRow> readManifest(const fs::path& folder) {
  std::map<std::string, ManifestRow> rows;
  auto csv = readCsv((folder / "MANIFEST.csv").string());
  if (!csv.ok()) return rows;
  for (const auto& r : csv->rows) {
    ManifestRow row;
    for (std::size_t i = 0; i < csv->header.size(); ++i) row.fields[csv->header[i]] = r[i];
    rows[row.fields["file"]] = row;
  }
  return rows;
}

double headHeight(const Clip& clip) {
  int head = clip.skeleton.find("Head");
  if (head < 0) head = clip.skeleton.find("head");
  auto rest = clip.skeleton.restPositions();
  double lo = 1e9;
  for (const auto& p : rest) lo = std::min(lo, p.y());
  return head < 0 ? -1 : rest[head].y() - lo;
}

struct Folder {
  const char* name;
  const char* frames_column;
};

TEST(SharedMocap, EveryBvhParsesWithManifestFrameCounts) {
  MOJO_REQUIRE_SHARED(shared);
  const Folder folders[] = {{"cmu_mb", "frames_in_file"},
                            {"cmu_li2018", "frames"},
                            {"hdm05_bvh", "frames"},
                            {"cmu_daz", "frames"},
                            {"cmu_daz_dance", "frames"}};
  int files = 0;
  for (const Folder& folder : folders) {
    fs::path root = fs::path(shared) / "data" / "mocap" / folder.name;
    auto manifest = readManifest(root);
    ASSERT_FALSE(manifest.empty()) << root;
    int in_folder = 0;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (formatExtension(e.path().string()) != "bvh") continue;
      std::string rel = fs::relative(e.path(), root).generic_string();
      rel.resize(rel.size() - 3);  // ".gz"
      auto loaded = loadClip(e.path().string());
      ASSERT_TRUE(loaded.ok()) << loaded.error().message();
      const Clip& clip = loaded->clip;
      ++files, ++in_folder;
      auto row = manifest.find(rel);
      ASSERT_NE(row, manifest.end()) << rel << " is not in MANIFEST.csv";
      EXPECT_EQ(std::to_string(clip.numFrames()), row->second.fields[folder.frames_column]) << rel;
      // Standing height: rest pose, feet to the top of the head (the head's end site). The
      // cgspeed MotionBuilder conversion drops the thorax offset (~12 cm, formats.md section 5),
      // so its figures stand 1.38 m and more; HDM05's conversion and the Daz skeletons keep it.
      bool cgspeed_mb =
          std::string(folder.name) == "cmu_mb" || std::string(folder.name) == "cmu_li2018";
      double h = restHeight(clip);
      EXPECT_GE(h, cgspeed_mb ? 1.3 : 1.4) << rel;
      EXPECT_LE(h, 2.0) << rel;
      EXPECT_GT(headHeight(clip), 0.75 * h) << rel;
      // cgspeed MotionBuilder files start with a synthetic T-pose; HDM05 files do not. (Daz
      // conversions sometimes start in the rest pose: not asserted.)
      bool tpose =
          !loaded->glitches.empty() && loaded->glitches[0].kind == GlitchKind::kSyntheticTPose;
      bool expect_tpose =
          std::string(folder.name) == "cmu_mb" || std::string(folder.name) == "cmu_li2018";
      if (std::string(folder.name).rfind("cmu_daz", 0) != 0) {
        EXPECT_EQ(tpose, expect_tpose) << folder.name << "/" << rel;
      }
    }
    EXPECT_EQ(in_folder, static_cast<int>(manifest.size())) << folder.name;
  }
  EXPECT_GT(files, 500);
}

TEST(SharedMocap, TrueFrameRates) {
  MOJO_REQUIRE_SHARED(shared);
  fs::path mocap = fs::path(shared) / "data" / "mocap";
  auto salsa = loadClip((mocap / "cmu_daz_dance/salsa/01.bvh.gz").string());
  ASSERT_TRUE(salsa.ok());
  EXPECT_EQ(salsa->clip.fps, 60.0);
  EXPECT_EQ(salsa->clip.source.header_fps, 120.0);
  auto raw = loadClip((mocap / "cmu_daz/16/16_01.bvh.gz").string());
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->clip.source.header_fps, 30.0);
  EXPECT_EQ(raw->clip.fps, 120.0);
  EXPECT_NEAR(raw->clip.source.unit_scale, 0.056444, 1e-6);  // raw amc2bvh: CMU units, detected
  // The real CMU trial index: every trial, and subject 60 (salsa) captured at 60 fps.
  std::string index = (mocap / "cmu_index/cmu_trials_index.csv").string();
  auto trials = loadCmuIndexForTest(index);
  ASSERT_TRUE(trials.ok());
  EXPECT_GT(*trials, 2000u);
  auto salsa_rate = findTrueFrameRate("/elsewhere/60_01.bvh", index);
  ASSERT_TRUE(salsa_rate.has_value());
  EXPECT_EQ(salsa_rate->fps, 60.0);
  EXPECT_EQ(findTrueFrameRate("/elsewhere/01_01.bvh", index)->fps, 120.0);
  auto daz = loadClip((mocap / "cmu_daz/02/02_01.bvh.gz").string());
  EXPECT_NEAR(daz->clip.source.unit_scale, 0.01, 1e-12);
}

TEST(SharedMocap, KnownGlitchesAreDetected) {
  MOJO_REQUIRE_SHARED(shared);
  fs::path mocap = fs::path(shared) / "data" / "mocap";
  auto kinds = [&](const std::string& rel) {
    auto loaded = loadClip((mocap / rel).string());
    EXPECT_TRUE(loaded.ok()) << rel;
    std::vector<std::pair<GlitchKind, int>> out;
    for (const auto& g : loaded->glitches) out.emplace_back(g.kind, g.last_frame);
    return out;
  };
  using K = GlitchKind;
  auto g0712 = kinds("cmu_mb/07/07_12.bvh.gz");
  ASSERT_GE(g0712.size(), 2u);
  EXPECT_EQ(g0712[1].first, K::kRootAtOrigin);
  auto g0910 = kinds("cmu_mb/09/09_10.bvh.gz");
  ASSERT_GE(g0910.size(), 2u);
  EXPECT_EQ(g0910[1].first, K::kRootAtOrigin);
  EXPECT_EQ(g0910[1].second, 4);  // "trim 5 frames": T-pose + 4 at the origin
  for (const char* rel :
       {"cmu_mb/01/01_07.bvh.gz", "cmu_mb/03/03_02.bvh.gz", "cmu_daz/03/03_02.bvh.gz"}) {
    auto g = kinds(rel);
    bool jump = false;
    for (auto& [k, f] : g) jump |= k == K::kRootJump;
    EXPECT_TRUE(jump) << rel;
  }
  for (const char* rel : {"cmu_daz/07/07_12.bvh.gz", "cmu_daz/09/09_10.bvh.gz"}) {
    auto g = kinds(rel);
    ASSERT_FALSE(g.empty()) << rel;
    EXPECT_EQ(g[0].first, K::kLeadingCorruption) << rel;
  }
  // A clean clip has nothing but its T-pose.
  EXPECT_EQ(kinds("cmu_mb/02/02_01.bvh.gz").size(), 1u);
}

TEST(SharedMocap, AsfAmcMatchesConvertedBvhWithinOneMillimetre) {
  MOJO_REQUIRE_SHARED(shared);
  fs::path mocap = fs::path(shared) / "data" / "mocap";
  const std::map<std::string, std::string> kAsfToBvh = {{"root", "Hips"},
                                                        {"lhipjoint", "LHipJoint"},
                                                        {"lfemur", "LeftUpLeg"},
                                                        {"ltibia", "LeftLeg"},
                                                        {"lfoot", "LeftFoot"},
                                                        {"ltoes", "LeftToeBase"},
                                                        {"rhipjoint", "RHipJoint"},
                                                        {"rfemur", "RightUpLeg"},
                                                        {"rtibia", "RightLeg"},
                                                        {"rfoot", "RightFoot"},
                                                        {"rtoes", "RightToeBase"},
                                                        {"lowerback", "LowerBack"},
                                                        {"upperback", "Spine"},
                                                        {"thorax", "Spine1"},
                                                        {"lowerneck", "Neck"},
                                                        {"upperneck", "Neck1"},
                                                        {"head", "Head"},
                                                        {"lclavicle", "LeftShoulder"},
                                                        {"lhumerus", "LeftArm"},
                                                        {"lradius", "LeftForeArm"},
                                                        {"lwrist", "LeftHand"},
                                                        {"lhand", "LeftFingerBase"},
                                                        {"lfingers", "LeftHandIndex1"},
                                                        {"lthumb", "LThumb"},
                                                        {"rclavicle", "RightShoulder"},
                                                        {"rhumerus", "RightArm"},
                                                        {"rradius", "RightForeArm"},
                                                        {"rwrist", "RightHand"},
                                                        {"rhand", "RightFingerBase"},
                                                        {"rfingers", "RightHandIndex1"},
                                                        {"rthumb", "RThumb"}};
  auto manifest = readManifest(mocap / "hdm05_bvh");
  int compared = 0, amc_files = 0;
  double worst = 0;
  for (const auto& [bvh_rel, row] : manifest) {
    std::string amc_rel = row.fields.at("source_amc");
    fs::path amc = mocap / (amc_rel + ".gz");
    ++amc_files;
    auto a = loadClip(amc.string());
    ASSERT_TRUE(a.ok()) << a.error().message();
    EXPECT_EQ(std::to_string(a->clip.numFrames()), row.fields.at("frames")) << amc_rel;
    if (compared >= 40) continue;  // joint-by-joint comparison on a subset keeps the test fast
    auto b = loadClip((mocap / "hdm05_bvh" / (bvh_rel + ".gz")).string());
    ASSERT_TRUE(b.ok());
    ASSERT_EQ(a->clip.numFrames(), b->clip.numFrames());
    for (int f = 0; f < a->clip.numFrames(); f += 7) {
      auto pa = forwardKinematics(a->clip, f), pb = forwardKinematics(b->clip, f);
      for (const auto& [asf_name, bvh_name] : kAsfToBvh) {
        int ja = a->clip.skeleton.find(asf_name), jb = b->clip.skeleton.find(bvh_name);
        ASSERT_GE(ja, 0) << asf_name;
        ASSERT_GE(jb, 0) << bvh_name;
        worst = std::max(worst, (pa[ja].position - pb[jb].position).norm());
      }
    }
    ++compared;
  }
  EXPECT_EQ(amc_files, 287);
  EXPECT_LT(worst, 1e-3) << "metres";
  std::printf("HDM05 ASF/AMC vs BVH: %d clips compared, worst joint difference %.3g mm\n", compared,
              worst * 1e3);
}

}  // namespace
}  // namespace mojo::engine
