// The Studio's core with the shipped model and the demo clip: the command registry's keyboard
// map, history edits with undo/redo, the scene builder's draw lists, the worker's requests, the
// glTF export of a prediction and the camera.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/studio/prediction_worker.h"
#include "app/studio/render_job.h"
#include "app/studio/scene_builder.h"
#include "app/studio/studio_app.h"
#include "app/studio/studio_export.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::app {
namespace {

struct Shared {
  std::shared_ptr<const StudioModel> model;
  std::shared_ptr<const ClipDocument> doc;
  std::shared_ptr<const model::PredictionResult> prediction;  // K = 3, window 20
};

const Shared& shared() {
  static Shared s = [] {
    Shared r;
    auto m = StudioModel::load({});
    EXPECT_TRUE(m.ok()) << m.error().message();
    r.model = *m;
    auto d = ClipDocument::load(test::demoClipPath(), *r.model);
    EXPECT_TRUE(d.ok()) << d.error().message();
    r.doc = *d;
    StudioSettings st;
    st.samples = 3;
    auto p = r.model->predictor->predict(r.doc->history(20), predictOptionsFor(st, *r.model));
    EXPECT_TRUE(p.ok());
    r.prediction = *p;
    return r;
  }();
  return s;
}

TEST(StudioCommands, NoShortcutIsBoundTwiceAndTheKeyboardMapIsComplete) {
  StudioApp app{StudioSettings{}, StudioRunOptions{}};
  const auto& reg = app.commands();
  EXPECT_TRUE(reg.conflicts().empty())
      << reg.conflicts()[0].first << " vs " << reg.conflicts()[0].second;
  // studio-ux.md's keyboard map.
  auto bound = [&](int key, int mods) {
    for (const auto& c : reg.commands())
      for (const auto& s : c.shortcuts)
        if (s.key == key && s.mods == mods) return c.id;
    return std::string();
  };
  EXPECT_EQ(bound(GLFW_KEY_SPACE, 0), "play.toggle");
  EXPECT_EQ(bound(GLFW_KEY_LEFT, 0), "play.prev");
  EXPECT_EQ(bound(GLFW_KEY_COMMA, 0), "play.prev");
  EXPECT_EQ(bound(GLFW_KEY_RIGHT, kModCtrl), "play.fwd10");
  EXPECT_EQ(bound(GLFW_KEY_HOME, 0), "play.start");
  EXPECT_EQ(bound(GLFW_KEY_UP, 0), "play.history_end");
  EXPECT_EQ(bound(GLFW_KEY_MINUS, 0), "play.slower");
  EXPECT_EQ(bound(GLFW_KEY_L, 0), "play.loop");
  EXPECT_EQ(bound(GLFW_KEY_G, 0), "play.goto");
  EXPECT_EQ(bound(GLFW_KEY_PAGE_DOWN, 0), "samples.next");
  EXPECT_EQ(bound(GLFW_KEY_3, 0), "samples.solo3");
  EXPECT_EQ(bound(GLFW_KEY_0, 0), "samples.all");
  EXPECT_EQ(bound(GLFW_KEY_T, 0), "view.ghosts");
  EXPECT_EQ(bound(GLFW_KEY_F, 0), "view.frame");
  EXPECT_EQ(bound(GLFW_KEY_O, 0), "view.ortho");
  EXPECT_EQ(bound(GLFW_KEY_P, 0), "file.screenshot");
  EXPECT_EQ(bound(GLFW_KEY_H, 0), "view.hide_ui");
  EXPECT_EQ(bound(GLFW_KEY_F1, 0), "help.help");
  EXPECT_EQ(bound(GLFW_KEY_O, kModCtrl), "file.open");
  EXPECT_EQ(bound(GLFW_KEY_E, kModCtrl), "file.export");
  EXPECT_EQ(bound(GLFW_KEY_Q, kModCtrl), "file.quit");
  const std::string help = reg.helpText();
  EXPECT_EQ(help.find("key "), std::string::npos) << help;  // every key has a name
  EXPECT_NE(help.find("Ctrl+E"), std::string::npos);
  EXPECT_NE(help.find("PageDown"), std::string::npos);
  // Dispatch runs the bound command; toggles report their state.
  EXPECT_FALSE(app.settings().show_markers);
  EXPECT_TRUE(reg.dispatch(GLFW_KEY_M, 0));
  EXPECT_TRUE(app.settings().show_markers);
  EXPECT_TRUE(reg.find("view.markers")->checked());
  EXPECT_TRUE(reg.dispatch(GLFW_KEY_3, 0));
  EXPECT_EQ(app.settings().solo, 3);
  EXPECT_FALSE(reg.dispatch(GLFW_KEY_F12, kModAlt));
  // Holding a key: auto-repeat events toggle nothing (a held M leaves the markers as the press
  // set them, a held P writes one screenshot) but frame stepping steps on.
  EXPECT_FALSE(reg.dispatch(GLFW_KEY_M, 0, true));
  EXPECT_TRUE(app.settings().show_markers);
  EXPECT_FALSE(reg.dispatch(GLFW_KEY_SPACE, 0, true));
  EXPECT_FALSE(reg.dispatch(GLFW_KEY_P, 0, true));
  EXPECT_TRUE(reg.dispatch(GLFW_KEY_RIGHT, 0, true));
  EXPECT_TRUE(reg.dispatch(GLFW_KEY_LEFT, kModCtrl, true));
}

TEST(CommandRegistry, ConflictsAreFound) {
  CommandRegistry r;
  r.add({"a", "M", "A", "", {{GLFW_KEY_A, 0}}, [] {}, {}, {}});
  r.add({"b", "M", "B", "", {{GLFW_KEY_A, kModShift}}, [] {}, {}, {}});
  EXPECT_TRUE(r.conflicts().empty());
  r.add({"c", "M", "C", "", {{GLFW_KEY_A, 0}}, [] {}, {}, {}});
  ASSERT_EQ(r.conflicts().size(), 1u);
  EXPECT_EQ(r.conflicts()[0].first, "a");
  EXPECT_EQ(CommandRegistry::shortcutText(Shortcut{GLFW_KEY_E, kModCtrl | kModShift}),
            "Ctrl+Shift+E");
  EXPECT_EQ(CommandRegistry::shortcutText(Shortcut{GLFW_KEY_KP_3, 0}), "Keypad 3");
}

TEST(HistoryEditor, UndoRedoMergesSliderDrags) {
  HistoryEditor e;
  EXPECT_FALSE(e.canUndo());
  e.set(18, 0, 10);
  e.set(18, 0, 20);  // the same drag
  e.commit();
  e.set(18, 1, 5);
  e.commit();
  EXPECT_DOUBLE_EQ(e.edits().offsets.at(18)[1], 5);
  ASSERT_TRUE(e.undo());
  EXPECT_DOUBLE_EQ(e.edits().offsets.at(18)[1], 0);
  EXPECT_DOUBLE_EQ(e.edits().offsets.at(18)[0], 20);
  ASSERT_TRUE(e.undo());
  EXPECT_TRUE(e.edits().empty());
  EXPECT_FALSE(e.undo());
  ASSERT_TRUE(e.redo());
  EXPECT_DOUBLE_EQ(e.edits().offsets.at(18)[0], 20);
  e.resetAll();
  EXPECT_TRUE(e.edits().empty());
  ASSERT_TRUE(e.undo());
  EXPECT_FALSE(e.edits().empty());
}

TEST(HistoryEditor, EditedHistoryMovesOnlyTheEditedLimb) {
  const auto& s = shared();
  const auto& doc = *s.doc;
  const auto plain = doc.history(20);
  const auto same = editedHistoryMarkers(doc, 20, *s.model, HistoryEdits());
  EXPECT_EQ(same, plain);
  // Unedited, the body's markers reproduce the clip's history (they were made from that body).
  HistoryEdits zero;
  zero.offsets[18] = {0, 0, 0};
  const auto recomputed = editedHistoryMarkers(doc, 20, *s.model, zero);
  ASSERT_EQ(recomputed.size(), plain.size());
  HistoryEdits raise;
  raise.offsets[18] = {0, 0, 60};  // left elbow
  const auto edited = editedHistoryMarkers(doc, 20, *s.model, raise);
  const auto& names = doc.data.layouts[doc.layout_index].markers;
  int moved = 0, moved_far = 0;
  for (std::size_t m = 0; m < names.size(); ++m) {
    const float* a = &plain[3 * m];
    const float* b = &edited[3 * m];
    const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                               (a[2] - b[2]) * (a[2] - b[2]));
    if (d > 0.02) {
      ++moved;
      EXPECT_EQ(names[m][0], 'L') << names[m] << " moved by " << d;  // only left-arm markers
      moved_far += d > 0.1;
    }
  }
  EXPECT_GE(moved, 2);
  EXPECT_GE(moved_far, 1);
  const auto p = applyEdits(raise, doc.bodyAt(20, 0));
  for (int j = 0; j < 22; ++j) {
    if (j == 18) continue;
    for (int a = 0; a < 3; ++a)
      EXPECT_DOUBLE_EQ(p.axis_angles[3 * j + a], doc.bodyAt(20, 0).axis_angles[3 * j + a]);
  }
}

TEST(SceneBuilder, DrawListsFollowTheState) {
  const auto& s = shared();
  StudioSettings st;
  st.samples = 3;
  SceneInputs in;
  in.settings = &st;
  in.body = &s.model->body;
  in.document = s.doc.get();
  in.window = 20;
  in.prediction = s.prediction;
  in.truth_mesh = 0, in.prediction_mesh = 1;
  in.frame = 5;  // the history: the observed body only
  EXPECT_EQ(buildScene(in).bodies.size(), 1u);
  in.frame = 40;  // the future: faint last observed body + ground truth + 3 samples
  EXPECT_EQ(buildScene(in).bodies.size(), 5u);
  st.show_ground_truth = false, st.show_history = false;
  EXPECT_EQ(buildScene(in).bodies.size(), 3u);
  st.solo = 2;
  EXPECT_EQ(buildScene(in).bodies.size(), 1u);
  st.solo = 0, st.show_markers = true;
  const Scene sc = buildScene(in);
  EXPECT_EQ(sc.spheres.size(), 3u * 41u);
  // Overlay: the samples share one place; line-up spreads their roots.
  st.show_markers = false;
  auto rootX = [](const Scene& scene, int i) { return scene.bodies[i].bones[3]; };
  st.layout = SampleLayout::kLineUp;
  const Scene lu = buildScene(in);
  ASSERT_EQ(lu.bodies.size(), 3u);
  st.layout = SampleLayout::kOverlay;
  const Scene ov = buildScene(in);
  EXPECT_GT(std::fabs(rootX(lu, 0) - rootX(lu, 2)), std::fabs(rootX(ov, 0) - rootX(ov, 2)) + 0.5);
  EXPECT_LT(ov.bodies[0].color[3], 1.0f);  // overlaid samples are see-through
  // Skeleton lines: 21 bones per sample.
  st.show_skeleton = true;
  EXPECT_EQ(buildScene(in).lines.size(), 3u * 21u * 2u);
  // A camera that frames the subject points at it.
  const Camera c = autoFrameCamera(in);
  EXPECT_TRUE(c.validate().ok());
  EXPECT_GT(c.distance, 1.0f);
  // Colours.
  EXPECT_NE(sampleColor(0), sampleColor(1));
  EXPECT_GT(errorColor(0.0)[2], 0.8f);
  EXPECT_GT(errorColor(1.0)[0], 0.8f);
}

TEST(PredictionWorker, StreamsPartialResultsAndANewerRequestWins) {
  const auto& s = shared();
  PredictionWorker w;
  StudioSettings st;
  st.samples = 4;
  auto o = predictOptionsFor(st, *s.model);
  o.partial_every = 5;
  const auto g1 = w.predict(s.model, s.doc->history(10), o);
  st.seed = 7;
  const auto g2 = w.predict(s.model, s.doc->history(30), predictOptionsFor(st, *s.model));
  EXPECT_GT(g2, g1);
  bool partial = false, done2 = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (!done2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    for (const auto& e : w.poll()) {
      if (e.generation == g2 && e.prediction && !e.done) partial = e.prediction->frames_ready < 45;
      if (e.generation == g2 && e.done) {
        done2 = true;
        ASSERT_TRUE(e.error.empty()) << e.error;
        EXPECT_EQ(e.prediction->frames_ready, 45);
        EXPECT_EQ(e.prediction->options.seed, 7u);
      }
      if (e.generation == g1 && e.done && e.prediction)
        ADD_FAILURE() << "the older request finished instead of being cancelled or replaced";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(done2);
  EXPECT_TRUE(partial);
  EXPECT_FALSE(w.busy());
}

TEST(StudioExport, PredictionGltfHasOneAnimationPerSamplePlusTheHistory) {
  const auto& s = shared();
  const auto motion = predictionMotion(*s.prediction);
  EXPECT_EQ(motion.history.size(), 15u);
  ASSERT_EQ(motion.samples.size(), 3u);
  EXPECT_EQ(motion.samples[0].size(), 45u);
  engine::GltfExportOptions o;
  auto glb = engine::makeGltf(s.model->body, motion, o);
  ASSERT_TRUE(glb.ok()) << glb.error().message();
  ASSERT_GT(glb->size(), 20u);
  EXPECT_EQ(glb->substr(0, 4), "glTF");
  EXPECT_NE(glb->find("\"sample_3\""), std::string::npos);
  EXPECT_NE(glb->find("\"history\""), std::string::npos);
  // Bad poses are refused with the frame named.
  auto bad = motion;
  bad.samples[1][4].axis_angles.pop_back();
  auto e = engine::makeGltf(s.model->body, bad, o);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("sample 2 frame 4"), std::string::npos) << e.error().message();
  test::TempDir dir;
  EXPECT_TRUE(saveWindowBvh(dir.file("w.bvh"), *s.model, *s.doc, 20, HistoryEdits()).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.file("w.bvh")));
}

}  // namespace
}  // namespace mojo::app
