// verify: checks the provenance chain of artifacts before the report quotes them (docs/report.md).
//
//   fragsim-verify [--quiet] [--root DIR] ARTIFACT...
//
// For each ARTIFACT and, recursively, every input its /provenance@inputs records
// ("<content hash>  <path>" lines; a relative path is taken from DIR, by default the current
// folder: the one make runs the stages in):
//   1. the file exists and is a committed fragsim artifact (not truncated, not foreign);
//   2. its content hash, recomputed, equals the one stored at commit (the file is unchanged);
//   3. the content hash its consumer recorded equals the input's hash now (the input was not
//      rebuilt or replaced after its consumer read it).
// Every artifact is read and hashed once, however many consumers it has. Prints the chain
// checked (artifacts, stages, code versions); a chain that mixes code versions is a warning, not
// a failure. It is not a stage: it writes nothing.
// Exit status: 0 the chain holds, 1 any failure (each printed, naming the file), 2 bad command line.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "fragsim/io/artifact.hpp"

namespace fs = std::filesystem;
using fragsim::io::ArtifactReader;

namespace {

/// What the check found about one artifact.
struct Node {
  bool readable = false;     ///< exists and opens as a committed fragsim artifact
  bool ok = false;           ///< readable and its hash verified (its inputs may still fail)
  std::string content_hash;  ///< the stored (= recomputed) hash, when ok
  std::string stage, schema, code_version;
  std::size_t n_inputs = 0;
};

class Verifier {
 public:
  Verifier(fs::path root, bool quiet) : root_(std::move(root)), quiet_(quiet) {}

  /// Checks `path` and everything upstream of it; `consumer` names who recorded it ("" for one
  /// given on the command line).
  const Node& visit(const fs::path& path, const std::string& consumer) {
    const std::string key = normal(path);
    if (auto it = nodes_.find(key); it != nodes_.end()) return it->second;
    if (!visiting_.insert(key).second) {
      fail(path.string() + ": is its own input (a provenance cycle)" + of(consumer));
      return nodes_[key];
    }
    Node node;
    check_one(path, consumer, node);
    visiting_.erase(key);
    return nodes_[key] = node;
  }

  [[nodiscard]] int failures() const { return static_cast<int>(failures_.size()); }

  /// The chain checked: counts by stage (pipeline order) and by code version (with the stages
  /// built by each); a warning when the chain mixes code versions.
  void summary() const {
    static const std::vector<std::string> order{"pack", "bond", "calibrate", "impact", "label", "fit"};
    const auto rank = [&](const std::string& s) {
      const auto it = std::find(order.begin(), order.end(), s);
      return std::pair{static_cast<std::size_t>(it - order.begin()), s};
    };
    std::map<std::pair<std::size_t, std::string>, int> stages;
    std::map<std::string, std::pair<int, std::set<std::pair<std::size_t, std::string>>>> versions;
    int bad = 0, dirty = 0;
    for (const auto& [path, n] : nodes_) {
      bad += !n.ok;
      if (!n.readable) continue;
      ++stages[rank(n.stage)];
      auto& v = versions[n.code_version];
      ++v.first;
      v.second.insert(rank(n.stage));
      if (n.code_version.ends_with("-dirty")) ++dirty;
    }
    std::string s, v;
    for (const auto& [name, count] : stages) s += (s.empty() ? "" : ", ") + name.second + " " + std::to_string(count);
    for (const auto& [name, what] : versions) {
      std::string by;
      for (const auto& st : what.second) by += (by.empty() ? "" : " ") + st.second;
      v += (v.empty() ? "" : ", ") + name + " (" + std::to_string(what.first) + ": " + by + ")";
    }
    std::printf("verify: %zu artifact(s) checked (%d missing, unreadable or changed); %zu stage(s): %s; "
                "%zu code version(s): %s\n",
                nodes_.size(), bad, stages.size(), s.empty() ? "none" : s.c_str(), versions.size(),
                v.empty() ? "none" : v.c_str());
    if (versions.size() > 1)
      std::printf("verify: warning: the chain mixes %zu code versions (its artifacts were built by different code; "
                  "a clean rebuild gives a single-version chain)\n", versions.size());
    if (dirty > 0)
      std::printf("verify: note: %d artifact(s) built from a source tree with uncommitted changes (-dirty)\n", dirty);
    if (failures_.empty()) {
      std::printf("verify: ok: every file exists, is unchanged since it was written, and is the one its consumers read\n");
    } else {
      std::printf("verify: FAILED: %zu problem(s), listed above\n", failures_.size());
    }
  }

 private:
  void check_one(const fs::path& path, const std::string& consumer, Node& node) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      fail(path.string() + ": missing" + of(consumer));
      return;
    }
    std::vector<fragsim::io::InputArtifact> inputs;
    try {
      const ArtifactReader r = ArtifactReader::open_any(path);
      const auto& p = r.provenance();
      node.readable = true;
      node.stage = p.stage;
      node.schema = p.schema_name;
      node.code_version = p.code_version;
      node.n_inputs = p.inputs.size();
      r.verify_content_hash();
      node.ok = true;
      node.content_hash = p.content_hash;
      inputs = p.inputs;
    } catch (const std::exception& e) {
      // The reader's messages start with the path.
      fail(std::string(e.what()) + of(consumer));
      return;
    }
    if (!quiet_) {
      std::printf("  ok: %s (%s, stage %s, code %s, %zu input(s), %.12s)\n", path.string().c_str(),
                  node.schema.c_str(), node.stage.c_str(), node.code_version.c_str(), node.n_inputs,
                  node.content_hash.c_str());
    }
    for (const auto& in : inputs) {
      const fs::path input = resolve(in.path);
      const Node& up = visit(input, path.string());
      if (up.ok && up.content_hash != in.content_hash) {
        fail(path.string() + ": records input " + input.string() + " with content hash " + in.content_hash +
             ", but that file now has content hash " + up.content_hash + " (stage " + up.stage +
             "): it was rebuilt or replaced after " + path.string() + " read it; rebuild " + path.string());
      }
    }
  }

  [[nodiscard]] fs::path resolve(const std::string& recorded) const {
    const fs::path p(recorded);
    return p.is_absolute() || root_.empty() ? p : root_ / p;
  }

  static std::string normal(const fs::path& p) {
    std::error_code ec;
    const fs::path w = fs::weakly_canonical(p, ec);
    return (ec ? fs::absolute(p).lexically_normal() : w).string();
  }

  static std::string of(const std::string& consumer) {
    return consumer.empty() ? "" : " (input of " + consumer + ")";
  }

  void fail(const std::string& message) {
    std::fflush(stdout);  // in order with the lines already printed
    std::fprintf(stderr, "fragsim-verify: error: %s\n", message.c_str());
    failures_.push_back(message);
  }

  fs::path root_;
  bool quiet_;
  std::map<std::string, Node> nodes_;
  std::set<std::string> visiting_;
  std::vector<std::string> failures_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fragsim verify: checks the provenance chain of artifacts (files, content hashes, recorded inputs)"};
  bool quiet = false;
  fs::path root;
  std::vector<fs::path> artifacts;
  app.add_flag("--quiet,-q", quiet, "print only the summary, warnings and failures");
  app.add_option("--root", root, "folder that relative input paths are taken from (default: the current one)")
      ->check(CLI::ExistingDirectory);
  app.add_option("artifacts", artifacts, "artifacts to check, with everything upstream of them")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    Verifier v(root, quiet);
    for (const fs::path& a : artifacts) v.visit(a, "");
    v.summary();
    return v.failures() == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fragsim-verify: error: %s\n", e.what());
    return 1;
  }
}
