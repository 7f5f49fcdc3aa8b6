// semloc-cloud: the organized clouds the stages build from a manifest's
// frames (PCD or depth + colour images), written as binary PCD files, with a
// manifest of them: the "converted once" copy of an image dataset, for a tool
// that reads only PCD or to check semloc's back-projection against another
// implementation (tools/check-rgbd). The stages themselves never write one.
//
//   semloc-cloud --manifest data/tum.json --out-folder pcd/ --out-manifest pcd/manifest.json
//   semloc-cloud --manifest data/tum.json --sequence desk --frame 1305031102.175304 --out-folder pcd/
#include <pcl/io/pcd_io.h>

#include <cctype>
#include <filesystem>
#include <iostream>

#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/manifest.hpp"
#include "semloc/rgbd.hpp"
#include "semloc/stage.hpp"

namespace fs = std::filesystem;

namespace {

std::string fileName(const std::string& id) {
  std::string out;
  for (char c : id) out += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ? c : '_';
  if (out.empty() || out[0] == '.') out = "f" + out;
  return out + ".pcd";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("semloc-cloud", "Write the clouds semloc builds from a manifest's frames as binary PCD files\n"
                               "(<out-folder>/<sequence>/<frame id>.pcd), and optionally a manifest of them");
  std::string manifest_path, sequence, frame, out_folder, out_manifest;
  auto& a = cli.app();
  a.add_option("--manifest", manifest_path, "dataset manifest (JSON)")->required();
  a.add_option("--sequence", sequence, "only this sequence (default: all)");
  a.add_option("--frame", frame, "only this frame id (needs --sequence)");
  a.add_option("--out-folder", out_folder, "folder of the PCD files")->required();
  a.add_option("--out-manifest", out_manifest, "manifest of the PCD files to write (same classes, labels, timestamps, objects)");
  return cli.run(argc, argv, [&] {
    if (!frame.empty() && sequence.empty()) throw Error("--frame needs --sequence");
    const Manifest m = loadManifest(manifest_path);
    Json in;
    {
      std::ifstream f(manifest_path);
      in = Json::parse(f);
    }
    Json seqs = Json::object();
    std::optional<Camera> camera;
    std::size_t written = 0;
    for (const auto& [name, frames] : m.sequences) {
      if (!sequence.empty() && name != sequence) continue;
      const fs::path dir = fs::path(out_folder) / name;
      fs::create_directories(dir);
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const ManifestFrame& mf = frames[i];
        if (!frame.empty() && mf.id != frame) continue;
        const FrameCloud fc = loadFrame(mf.cloud, m.camera);
        // the camera as the manifest gives it (scaled to the images' size at load, as a PCD frame's is)
        const Camera own = isImageSpec(mf.cloud) ? parseSourceSpec(mf.cloud).camera : m.camera;
        if (camera && !out_manifest.empty() && cameraJson(*camera) != cameraJson(own))
          fail(manifest_path, "frame '" + mf.id + "' has other intrinsics than the frames before it: a PCD manifest has one camera");
        camera = own;
        const fs::path pcd = dir / fileName(mf.id);
        const std::string tmp = pcd.string() + ".tmp";
        if (pcl::io::savePCDFileBinary(tmp, *fc.cloud) != 0) fail(tmp, "cannot write PCD");
        fs::rename(tmp, pcd);
        ++written;
        Json f = in["sequences"][name][i];
        for (const char* k : {"depth", "color", "mat", "index", "camera"}) f.erase(k);
        f["cloud"] = fs::absolute(pcd).lexically_normal().string();
        seqs[name].push_back(f);
      }
    }
    if (written == 0) throw Error("no frame matched --sequence/--frame in " + manifest_path);
    if (!out_manifest.empty()) {
      Json out = in;
      out.erase("depth_encoding");
      out["sequences"] = seqs;
      out["camera"] = cameraJson(*camera);
      writeFileAtomic(out_manifest, out.dump(2) + "\n");
      loadManifest(out_manifest);
    }
    cli.report("wrote " + std::to_string(written) + " PCD files under " + out_folder +
               (out_manifest.empty() ? "" : " and " + out_manifest));
  });
}
