#include "experiments/slurm.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/options.h"
#include "experiments/cache.h"
#include "experiments/runner.h"
#include "experiments/stages.h"
#include "matcher/feature_store.h"
#include "matcher/global_descriptor.h"

namespace fs = std::filesystem;

namespace janus::experiments {

void SlurmOptions::Check() const {
  JANUS_CHECK_OPTION(SlurmOptions, shards, shards >= 0);
  JANUS_CHECK_OPTION(SlurmOptions, cpus_per_task, cpus_per_task >= 0);
  JANUS_CHECK_OPTION(SlurmOptions, threads, threads >= 0);
}

namespace {

// Single-quoted for /bin/sh and bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CommandOutput {
  int exit_code = -1;
  std::string out;  // stdout and stderr.
};

// Runs a shell command, capturing stdout and stderr together.
CommandOutput Run(const std::string& command) {
  CommandOutput r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  return s.substr(i);
}

fs::path SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("janus") : p;
}

// The shards' unit lists: unit i belongs to shard i % N (experiments/runner.cc).
std::vector<std::vector<WorkUnit>> UnitsByShard(const SweepSpec& spec, int shards) {
  std::vector<std::vector<WorkUnit>> by(shards);
  const auto units = PlanUnits(spec);
  for (size_t i = 0; i < units.size(); ++i) by[i % shards].push_back(units[i]);
  return by;
}

bool UnitDone(const SweepSpec& spec, const WorkUnit& u) {
  return fs::exists(UnitPath(spec, u));
}

// The planning step: features of the reference and of every query traverse, the VLAD
// codebook and the global descriptors, into the same stores and stage cache the runner
// uses, so that shards only read them.
void PlanningStep(const SweepSpec& spec) {
  const Dataset dataset = Dataset::Open(spec.dataset);
  auto extractor = FeatureExtractor::Create(spec.features);
  const fs::path store_root = DefaultFeatureStoreRoot(dataset);
  JANUS_LOG_INFO("slurm planning step: features of {}/{} and {} query traverse(s)",
                 spec.reference.traverse, spec.reference.camera, spec.queries.size());
  const StoredFeatures ref = FeaturesStage(dataset, spec.reference, *extractor, store_root);
  std::vector<StoredFeatures> queries;
  for (const auto& q : spec.queries) queries.push_back(FeaturesStage(dataset, q, *extractor, store_root));
  // The learned global head has no codebook to fit; each shard encodes its own traverses.
  if (spec.ResolvedRetrieval() == "learned") return;

  StageCache cache = DatasetStageCache(dataset);
  std::string vlad_key;
  const Vlad vlad = VladStage(cache, ref.folder, ref.Frames(), spec.vlad, &vlad_key);
  auto encode = [&](const StoredFeatures& features) {
    GlobalStage(cache, features.folder, vlad_key, false, [&] { return EncodeAll(vlad, features.Frames()); });
  };
  encode(ref);
  for (const auto& q : queries) encode(q);
}

struct JobFile {
  std::string sweep;
  fs::path spec;  // The job folder's sweep.yaml.
  int shards = 0;
  struct Submission {
    std::string array_job_id, merge_job_id;
    std::vector<int> shards;
  };
  std::vector<Submission> submissions;
};

void WriteJobFile(const fs::path& dir, const JobFile& job) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "sweep" << YAML::Value << job.sweep << YAML::Key << "spec"
    << YAML::Value << job.spec.string() << YAML::Key << "shards" << YAML::Value << job.shards
    << YAML::Key << "submissions" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : job.submissions) {
    e << YAML::BeginMap << YAML::Key << "array" << YAML::Value << s.array_job_id << YAML::Key
      << "merge" << YAML::Value << s.merge_job_id << YAML::Key << "shards" << YAML::Value
      << YAML::Flow << s.shards << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  WriteFileAtomic(dir / "job.yaml", std::string(e.c_str()) + "\n");
}

JobFile ReadJobFile(const fs::path& dir) {
  const fs::path path = dir / "job.yaml";
  if (!fs::exists(path))
    JANUS_INPUT_ERROR(dir.string() << ": not a janus Slurm job folder (no job.yaml)");
  YAML::Node n = LoadYamlFile(path);
  JobFile job;
  try {
    job.sweep = n["sweep"].as<std::string>();
    job.spec = n["spec"].as<std::string>();
    job.shards = n["shards"].as<int>();
    for (const auto& s : n["submissions"]) {
      JobFile::Submission sub;
      sub.array_job_id = s["array"].as<std::string>();
      sub.merge_job_id = s["merge"].as<std::string>();
      sub.shards = s["shards"].as<std::vector<int>>();
      job.submissions.push_back(sub);
    }
  } catch (const YAML::Exception& e) {
    JANUS_INPUT_ERROR(path.string() << ": malformed job file (" << e.what() << ")");
  }
  if (job.shards < 1) JANUS_INPUT_ERROR(path.string() << ": key 'shards': must be >= 1");
  return job;
}

std::string ArrayList(const std::vector<int>& shards) {
  std::string s;
  for (int i : shards) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

std::string ParseJobId(const CommandOutput& r, const std::string& what) {
  // --parsable prints "<id>" or "<id>;<cluster>"; warnings may precede it.
  std::string last;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line))
    if (!Trim(line).empty()) last = Trim(line);
  last = last.substr(0, last.find(';'));
  const bool numeric = !last.empty() && std::all_of(last.begin(), last.end(), ::isdigit);
  if (r.exit_code != 0 || !numeric)
    JANUS_FAILURE("sbatch (" << what << ") failed with exit code " << r.exit_code << ": "
                             << Trim(r.out));
  return last;
}

// Submits the array (the given shards) and the merge job depending on it.
JobFile::Submission Submit(const fs::path& dir, const std::vector<int>& shards) {
  JobFile::Submission sub;
  sub.shards = shards;
  std::string dependency;
  if (!shards.empty()) {
    sub.array_job_id = ParseJobId(Run("sbatch --parsable --array=" + ArrayList(shards) + " " +
                                      Quote((dir / "array.sbatch").string())),
                                  "array");
    dependency = " --dependency=afterok:" + sub.array_job_id;
  }
  try {
    sub.merge_job_id = ParseJobId(
        Run("sbatch --parsable" + dependency + " " + Quote((dir / "merge.sbatch").string())),
        "merge");
  } catch (const Failure&) {
    if (!sub.array_job_id.empty()) Run("scancel " + sub.array_job_id);
    throw;
  }
  return sub;
}

// `scontrol -o show job ID`: state per array task (key -1 for a plain job). Pending
// array remainders ("ArrayTaskId=3-5") are expanded. Empty when the scheduler does not
// answer or no longer knows the job.
std::map<int, std::string> SlurmStates(const std::string& job_id, bool* reachable) {
  std::map<int, std::string> states;
  if (job_id.empty()) return states;
  const CommandOutput r = Run("scontrol -o show job " + job_id);
  if (r.exit_code != 0) {
    if (r.out.find("Invalid job id") != std::string::npos) *reachable = true;
    return states;
  }
  *reachable = true;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    auto field = [&](const std::string& key) {
      const size_t p = line.find(" " + key + "=");
      const size_t q = line.rfind(key + "=", 0) == 0 ? 0 : std::string::npos;
      const size_t start = p != std::string::npos ? p + key.size() + 2
                           : q == 0 ? key.size() + 1 : std::string::npos;
      if (start == std::string::npos) return std::string();
      return line.substr(start, line.find(' ', start) - start);
    };
    const std::string state = field("JobState");
    if (state.empty()) continue;
    std::string tasks = field("ArrayTaskId");
    if (tasks.empty()) {
      states[-1] = state;
      continue;
    }
    tasks = tasks.substr(0, tasks.find('%'));
    for (const std::string& part : SplitFields(tasks)) {
      const size_t dash = part.find('-');
      try {
        const int a = std::stoi(part.substr(0, dash));
        const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
        for (int i = a; i <= b; ++i) states[i] = state;
      } catch (const std::exception&) {
      }
    }
  }
  return states;
}

bool IsRunning(const std::string& s) {
  return s == "RUNNING" || s == "COMPLETING" || s == "CONFIGURING" || s == "SUSPENDED" ||
         s == "STAGE_OUT" || s == "RESIZING" || s == "SIGNALING";
}
bool IsPending(const std::string& s) {
  return s == "PENDING" || s == "REQUEUED" || s == "REQUEUE_HOLD" || s == "REQUEUE_FED" ||
         s == "RESV_DEL_HOLD";
}
bool IsFailed(const std::string& s) {
  return !s.empty() && s != "COMPLETED" && !IsRunning(s) && !IsPending(s);
}

int ReadExitCode(const fs::path& p) {
  if (!fs::exists(p)) return -1;
  try {
    return std::stoi(ReadFile(p));
  } catch (const std::exception&) {
    return -1;
  }
}

std::string ShardScript(const SweepSpec& spec, const SlurmOptions& o, const fs::path& dir,
                        const fs::path& yaml, int shards, const fs::path& janus) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# janus sweep '" << spec.name << "': one array task per shard (docs/cluster.md).\n"
    << "#SBATCH --job-name=janus-" << spec.name << "\n"
    << "#SBATCH --array=0-" << shards - 1 << "\n"
    << "#SBATCH --output=" << (dir / "logs" / "shard_%a.out").string() << "\n";
  auto directives = [&](std::ostringstream& out) {
    if (!o.partition.empty()) out << "#SBATCH --partition=" << o.partition << "\n";
    if (!o.time.empty()) out << "#SBATCH --time=" << o.time << "\n";
    if (o.cpus_per_task > 0) out << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
    if (!o.mem.empty()) out << "#SBATCH --mem=" << o.mem << "\n";
    if (!o.account.empty()) out << "#SBATCH --account=" << o.account << "\n";
    for (const auto& x : o.sbatch_options) out << "#SBATCH " << x << "\n";
  };
  directives(s);
  const int threads = o.threads > 0 ? o.threads : o.cpus_per_task;
  const std::string state = (dir / "state").string();
  s << "set -u\n"
    << "i=${SLURM_ARRAY_TASK_ID:?not an array task}\n"
    << "mkdir -p " << Quote(state) << "\n"
    << "rm -f " << Quote(state) << "/shard_$i.rc\n"
    << "echo \"${SLURM_ARRAY_JOB_ID:-}_$i $(hostname) $(date -u +%FT%TZ)\" > " << Quote(state)
    << "/shard_$i.started\n"
    << "# Fault injection for tests and drills: JANUS_SLURM_FAIL_SHARDS=1,3 fails those shards.\n"
    << "if [[ \",${JANUS_SLURM_FAIL_SHARDS:-},\" == *\",$i,\"* ]]; then\n"
    << "  echo \"janus: shard $i failed on purpose (JANUS_SLURM_FAIL_SHARDS)\" >&2\n"
    << "  rc=3\n"
    << "else\n"
    << "  " << Quote(janus.string()) << " sweep " << Quote(yaml.string()) << " --shard \"$i/"
    << shards << "\" --no-merge";
  if (threads > 0) s << " --threads " << threads;
  s << "\n  rc=$?\n"
    << "fi\n"
    << "echo $rc > " << Quote(state) << "/shard_$i.rc.tmp && mv -f " << Quote(state)
    << "/shard_$i.rc.tmp " << Quote(state) << "/shard_$i.rc\n"
    << "exit $rc\n";
  return s.str();
}

std::string MergeScript(const SweepSpec& spec, const SlurmOptions& o, const fs::path& dir,
                        const fs::path& yaml, const fs::path& janus) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# janus sweep '" << spec.name << "': merge of every shard's units (docs/cluster.md).\n"
    << "# Submitted with --dependency=afterok:<array job>; a failed shard cancels it.\n"
    << "#SBATCH --job-name=janus-" << spec.name << "-merge\n"
    << "#SBATCH --output=" << (dir / "logs" / "merge.out").string() << "\n"
    << "#SBATCH --kill-on-invalid-dep=yes\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (o.cpus_per_task > 0) s << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  if (!o.mem.empty()) s << "#SBATCH --mem=" << o.mem << "\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  for (const auto& x : o.sbatch_options) s << "#SBATCH " << x << "\n";
  const std::string state = (dir / "state").string();
  s << "set -u\n"
    << "mkdir -p " << Quote(state) << "\n"
    << "rm -f " << Quote(state) << "/merge.rc\n"
    << Quote(janus.string()) << " sweep " << Quote(yaml.string()) << " --merge"
    << (o.report ? "" : " --no-report") << "\n"
    << "rc=$?\n"
    << "echo $rc > " << Quote(state) << "/merge.rc.tmp && mv -f " << Quote(state)
    << "/merge.rc.tmp " << Quote(state) << "/merge.rc\n"
    << "exit $rc\n";
  return s.str();
}

}  // namespace

std::string SlurmSubmission::BriefReport() const {
  std::ostringstream s;
  s << "slurm job folder " << job_dir.string() << ": " << shards << " shards";
  if (array_job_id.empty() && merge_job_id.empty()) {
    s << " (dry run: nothing submitted)\n"
      << "  submit with: sh " << (job_dir / "submit.sh").string() << "\n";
    return s.str();
  }
  s << "\n";
  if (!array_job_id.empty())
    s << "  array job " << array_job_id << " (shards " << ArrayList(submitted) << ")\n";
  s << "  merge job " << merge_job_id
    << (array_job_id.empty() ? "" : " (after the array succeeds)") << "\n"
    << "  follow: squeue -j " << (array_job_id.empty() ? "" : array_job_id + ",") << merge_job_id
    << "   |  sacct -j " << (array_job_id.empty() ? "" : array_job_id + ",") << merge_job_id
    << "   |  janus sweep --status " << job_dir.string() << "\n"
    << "  logs: " << (job_dir / "logs").string() << "/; unfinished shards: janus sweep --resume "
    << job_dir.string() << "\n";
  return s.str();
}

SlurmSubmission SubmitSweep(const SweepSpec& in_spec, const SlurmOptions& options) {
  options.Check();
  in_spec.Check();
  if (!in_spec.world.empty())
    JANUS_INPUT_ERROR("--slurm: sweep '" << in_spec.name << "' generates its data (world: "
                                         << in_spec.world.string() << "); generate the datasets with `janus "
                                            "generate` and submit a sweep with 'dataset:' for each");
  CheckSweepOutput(in_spec);
  SweepSpec spec = in_spec;
  spec.dataset = fs::absolute(spec.dataset).lexically_normal();
  spec.output = fs::absolute(spec.output).lexically_normal();
  const fs::path dir =
      fs::absolute(options.job_dir.empty() ? spec.output / "slurm" : options.job_dir);
  const int units = static_cast<int>(PlanUnits(spec).size());
  const int shards = std::max(1, std::min(options.shards > 0 ? options.shards : units, units));
  if (options.shards > units)
    JANUS_LOG_WARN("--shards {} > {} work units: using {} shards", options.shards, units, shards);
  if (fs::exists(dir / "job.yaml") && !ReadJobFile(dir).submissions.empty())
    JANUS_INPUT_ERROR(dir.string() << ": a submitted job folder already exists; follow it with "
                                      "`janus sweep --status "
                                   << dir.string() << "`, resume it with --resume, or remove it");

  // The resolved sweep: the original YAML with absolute dataset and output paths.
  YAML::Node yaml = spec.source_file.empty() ? YAML::Node() : LoadYamlFile(spec.source_file);
  if (!yaml.IsMap()) JANUS_INPUT_ERROR("--slurm needs a sweep YAML file");
  yaml["dataset"] = spec.dataset.string();
  yaml["output"] = spec.output.string();
  YAML::Emitter e;
  e << yaml;
  const SweepSpec check = [&] {
    // The copy must load to the same sweep (same units) as the original.
    fs::create_directories(dir);
    WriteFileAtomic(dir / "sweep.yaml.check", std::string(e.c_str()) + "\n");
    SweepSpec s = LoadSweepSpec(dir / "sweep.yaml.check");
    fs::remove(dir / "sweep.yaml.check");
    return s;
  }();
  const auto a = PlanUnits(spec), b = PlanUnits(check);
  for (size_t i = 0; i < a.size(); ++i)
    if (i >= b.size() || a[i].key != b[i].key)
      JANUS_FAILURE("the resolved sweep YAML does not describe the same units as "
                    << spec.source_file.string());

  // Dataset and stages first, so a bad input fails here and not in N tasks.
  PlanningStep(spec);

  const fs::path janus = options.janus_binary.empty() ? SelfExe() : fs::absolute(options.janus_binary);
  const fs::path yaml_path = dir / "sweep.yaml";
  fs::create_directories(dir / "logs");
  fs::create_directories(dir / "state");
  WriteFileAtomic(yaml_path, "# Resolved from " + fs::absolute(spec.source_file).string() +
                                 " by janus sweep --slurm\n" + std::string(e.c_str()) + "\n");
  WriteFileAtomic(dir / "array.sbatch", ShardScript(spec, options, dir, yaml_path, shards, janus));
  WriteFileAtomic(dir / "merge.sbatch", MergeScript(spec, options, dir, yaml_path, janus));
  WriteFileAtomic(dir / "submit.sh",
                  "#!/bin/sh\n# Submits the shards and the dependent merge (what janus sweep "
                  "--slurm did).\nset -e\ncd " + Quote(dir.string()) +
                      "\na=$(sbatch --parsable array.sbatch)\na=${a%%;*}\n"
                      "m=$(sbatch --parsable --dependency=afterok:$a merge.sbatch)\n"
                      "echo \"array job $a, merge job ${m%%;*}\"\n");
  for (const char* f : {"array.sbatch", "merge.sbatch", "submit.sh"})
    fs::permissions(dir / f, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  JobFile job;
  job.sweep = spec.name;
  job.spec = yaml_path;
  job.shards = shards;
  SlurmSubmission result;
  result.job_dir = dir;
  result.shards = shards;
  if (!options.dry_run) {
    std::vector<int> all(shards);
    for (int i = 0; i < shards; ++i) all[i] = i;
    job.submissions.push_back(Submit(dir, all));
    result.submitted = all;
    result.array_job_id = job.submissions.back().array_job_id;
    result.merge_job_id = job.submissions.back().merge_job_id;
  }
  WriteJobFile(dir, job);
  return result;
}

SweepJobStatus ReadSweepJobStatus(const fs::path& in_dir) {
  const fs::path dir = fs::absolute(in_dir);
  const JobFile job = ReadJobFile(dir);
  const SweepSpec spec = LoadSweepSpec(job.spec);
  SweepJobStatus st;
  st.job_dir = dir;
  st.sweep = job.sweep;
  const auto by_shard = UnitsByShard(spec, job.shards);
  // The latest submission of each shard.
  std::map<int, std::string> array_of;
  for (const auto& sub : job.submissions)
    for (int i : sub.shards) array_of[i] = sub.array_job_id;
  std::map<std::string, std::map<int, std::string>> states;
  for (const auto& [i, id] : array_of)
    if (!states.count(id)) states[id] = SlurmStates(id, &st.scheduler_reachable);
  for (int i = 0; i < job.shards; ++i) {
    ShardStatus s;
    s.index = i;
    s.units_total = static_cast<int>(by_shard[i].size());
    for (const auto& u : by_shard[i]) s.units_done += UnitDone(spec, u);
    s.exit_code = ReadExitCode(dir / "state" / ("shard_" + std::to_string(i) + ".rc"));
    if (array_of.count(i)) {
      s.job_id = array_of[i] + "_" + std::to_string(i);
      const auto& m = states[array_of[i]];
      if (m.count(i)) s.slurm_state = m.at(i);
    }
    const bool started = fs::exists(dir / "state" / ("shard_" + std::to_string(i) + ".started"));
    if (s.units_done == s.units_total && s.exit_code <= 0)
      s.state = "done";
    else if (IsRunning(s.slurm_state))
      s.state = "running";
    else if (IsPending(s.slurm_state))
      s.state = "pending";
    else if (s.exit_code > 0 || IsFailed(s.slurm_state) || s.slurm_state == "COMPLETED")
      s.state = "failed";
    else if (started && s.exit_code < 0 && !st.scheduler_reachable)
      s.state = "running";  // Started, not ended, scheduler silent.
    else if (started && s.exit_code < 0)
      s.state = "failed";  // The scheduler forgot it and it never wrote its exit code.
    else
      s.state = "pending";
    st.units_total += s.units_total;
    st.units_done += s.units_done;
    st.shards.push_back(s);
  }
  if (!job.submissions.empty()) st.merge_job_id = job.submissions.back().merge_job_id;
  const auto m = SlurmStates(st.merge_job_id, &st.scheduler_reachable);
  if (m.count(-1)) st.merge_slurm_state = m.at(-1);
  const int merge_rc = ReadExitCode(dir / "state" / "merge.rc");
  const bool merged = fs::exists(spec.output / "results.sqlite");
  if (merge_rc == 0 && merged)
    st.merge_state = "done";
  else if (IsRunning(st.merge_slurm_state))
    st.merge_state = "running";
  else if (IsPending(st.merge_slurm_state))
    st.merge_state = "pending";
  else if (merge_rc > 0 || IsFailed(st.merge_slurm_state))
    st.merge_state = "failed";
  else if (merged)
    st.merge_state = "done";
  else
    st.merge_state = "pending";
  return st;
}

std::string SweepJobStatus::Report() const {
  std::ostringstream s;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "sweep %s: %zu shards, %d/%d units done (%.0f%%)%s\n",
                sweep.c_str(), shards.size(), units_done, units_total,
                units_total ? 100.0 * units_done / units_total : 0.0,
                scheduler_reachable ? "" : "; scheduler not reachable, from files only");
  s << buf;
  for (const auto& sh : shards) {
    std::snprintf(buf, sizeof(buf), "  shard %-3d %-8s %d/%d units", sh.index, sh.state.c_str(),
                  sh.units_done, sh.units_total);
    s << buf;
    if (!sh.job_id.empty())
      s << "  job " << sh.job_id << (sh.slurm_state.empty() ? "" : " " + sh.slurm_state);
    if (sh.exit_code >= 0) s << "  exit " << sh.exit_code;
    if (sh.state == "failed" &&
        fs::exists(job_dir / "logs" / ("shard_" + std::to_string(sh.index) + ".out")))
      s << "  log " << (job_dir / "logs" / ("shard_" + std::to_string(sh.index) + ".out")).string();
    s << "\n";
  }
  s << "  merge     " << merge_state;
  if (!merge_job_id.empty())
    s << "  job " << merge_job_id << (merge_slurm_state.empty() ? "" : " " + merge_slurm_state);
  if (merge_state == "failed" && fs::exists(job_dir / "logs" / "merge.out"))
    s << "  log " << (job_dir / "logs" / "merge.out").string();
  s << "\n";
  int unfinished = 0;
  for (const auto& sh : shards) unfinished += sh.state == "failed";
  if (unfinished)
    s << "  " << unfinished << " shard(s) failed: janus sweep --resume " << job_dir.string() << "\n";
  return s.str();
}

SlurmSubmission ResumeSweep(const fs::path& in_dir, bool dry_run) {
  const fs::path dir = fs::absolute(in_dir);
  JobFile job = ReadJobFile(dir);
  const SweepJobStatus st = ReadSweepJobStatus(dir);
  std::vector<int> todo;
  for (const auto& s : st.shards) {
    if (s.state == "running" || (s.state == "pending" && !s.slurm_state.empty()))
      JANUS_INPUT_ERROR(dir.string() << ": shard " << s.index << " is still " << s.state
                                     << " (job " << s.job_id
                                     << "); wait for it or scancel it, then resume");
    if (s.state != "done") todo.push_back(s.index);
  }
  if (st.merge_state == "running" || (st.merge_state == "pending" && !st.merge_slurm_state.empty()))
    JANUS_INPUT_ERROR(dir.string() << ": the merge job " << st.merge_job_id << " is still "
                                   << st.merge_state << "; wait for it or scancel it");
  SlurmSubmission result;
  result.job_dir = dir;
  result.shards = job.shards;
  result.submitted = todo;
  if (todo.empty() && st.merge_state == "done") {
    JANUS_LOG_INFO("sweep {}: every shard finished and the results are merged", job.sweep);
    return result;
  }
  if (dry_run) return result;
  for (int i : todo) {
    std::error_code ec;
    fs::remove(dir / "state" / ("shard_" + std::to_string(i) + ".rc"), ec);
    fs::remove(dir / "state" / ("shard_" + std::to_string(i) + ".started"), ec);
  }
  std::error_code ec;
  fs::remove(dir / "state" / "merge.rc", ec);
  job.submissions.push_back(Submit(dir, todo));
  result.array_job_id = job.submissions.back().array_job_id;
  result.merge_job_id = job.submissions.back().merge_job_id;
  WriteJobFile(dir, job);
  return result;
}

}  // namespace janus::experiments
