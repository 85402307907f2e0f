// `janus sweep --slurm` against a real one-node Slurm cluster on localhost (munged,
// slurmctld and slurmd started here with every path under a temporary folder, recipe in
// ../shared/guides/SLURM.md): 3 shards merge to the byte-identical results of a local run,
// a failed shard cancels the merge (no results.sqlite), --status names it, --resume
// finishes the sweep. Every daemon is stopped by PID, within a bound, also on failure.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io.h"
#include "experiments/runner.h"
#include "experiments/slurm.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;
using Clock = std::chrono::steady_clock;

int Sh(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

// Alive and not a zombie.
bool Alive(pid_t pid) {
  if (pid <= 0 || ::kill(pid, 0) != 0) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(stat, line);
  const size_t p = line.rfind(')');
  return !(p != std::string::npos && p + 2 < line.size() && line[p + 2] == 'Z');
}

pid_t ReadPid(const fs::path& pidfile, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    std::ifstream in(pidfile);
    long pid = 0;
    if (in >> pid && pid > 0) return static_cast<pid_t>(pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

// Waits until `pid` is gone; SIGTERM after `term_after_s`, SIGKILL after `kill_after_s`.
void Reap(pid_t pid, double term_after_s, double kill_after_s) {
  if (pid <= 0) return;
  const auto t0 = Clock::now();
  bool termed = false;
  while (Alive(pid)) {
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s > kill_after_s) {
      ::kill(pid, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      return;
    }
    if (s > term_after_s && !termed) {
      ::kill(pid, SIGTERM);
      termed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

std::string Tail(const fs::path& p) {
  if (!fs::exists(p)) return "(no " + p.string() + ")";
  const std::string s = ReadFile(p);
  return p.filename().string() + ": " + (s.size() > 600 ? s.substr(s.size() - 600) : s);
}

// A one-node Slurm cluster on localhost, stopped by PID on destruction (RAII guard).
class LocalSlurm {
 public:
  ~LocalSlurm() { Stop(); }

  // "" when the node is idle, else why it could not start.
  std::string Start(const fs::path& dir) {
    dir_ = dir;
    for (const char* b : {"/usr/sbin/munged", "/usr/sbin/slurmctld", "/usr/sbin/slurmd",
                          "/usr/bin/sbatch", "/usr/bin/scontrol", "/usr/sbin/mungekey"})
      if (!fs::exists(b))
        return std::string(b) + " missing: install slurm-wlm and munge (scripts/setup)";
    if (::geteuid() != 0) return "needs root (SlurmUser=root, munged runs as user munge)";
    if (!::getpwnam("munge")) return "no 'munge' user (install munge)";
    fs::create_directories(dir / "state");
    fs::create_directories(dir / "spool");
    // munged refuses a socket folder without execute permission for all, up to the root.
    fs::permissions(dir.parent_path(), fs::perms(0755));
    fs::permissions(dir, fs::perms(0755));
    const fs::path key_dir = dir / "munge", run_dir = dir / "munge-run";
    socket_ = run_dir / "munge.socket.2";
    if (Sh("install -d -o munge -g munge -m 0700 " + key_dir.string() +
           " && install -d -o munge -g munge -m 0755 " + run_dir.string() +
           " && mungekey --create --keyfile=" + (key_dir / "munge.key").string() +
           " && chown munge:munge " + (key_dir / "munge.key").string()) != 0)
      return "could not create the munge key";
    const int ctld_port = FreePort(), slurmd_port = FreePort();
    if (!ctld_port || !slurmd_port || ctld_port == slurmd_port) return "no free TCP port";
    const std::string d = dir.string();
    conf_ = dir / "slurm.conf";
    std::ofstream(conf_) << "ClusterName=janustest\nSlurmctldHost=localhost\n"
                         << "SlurmctldPort=" << ctld_port << "\nSlurmdPort=" << slurmd_port << "\n"
                         << "SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\n"
                         << "AuthInfo=socket=" << socket_.string() << "\n"
                         << "MpiDefault=none\nProctrackType=proctrack/linuxproc\n"
                         << "TaskPlugin=task/none\nSelectType=select/cons_tres\n"
                         << "SelectTypeParameters=CR_Core\nSchedulerType=sched/backfill\n"
                         << "SchedulerParameters=batch_sched_delay=0\n"
                         << "DependencyParameters=kill_invalid_depend\nMailProg=/bin/true\n"
                         << "ReturnToService=2\n"
                         << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\n"
                         << "SlurmctldPidFile=" << d << "/slurmctld.pid\n"
                         << "SlurmdPidFile=" << d << "/slurmd.pid\n"
                         << "SlurmctldLogFile=" << d << "/slurmctld.log\n"
                         << "SlurmdLogFile=" << d << "/slurmd.log\n"
                         << "AccountingStorageType=accounting_storage/none\n"
                         << "JobAcctGatherType=jobacct_gather/none\nJobCompType=jobcomp/none\n"
                         << "NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=500 State=UNKNOWN\n"
                         << "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n";
    ::setenv("SLURM_CONF", conf_.c_str(), 1);

    if (Sh("runuser -u munge -- /usr/sbin/munged --key-file=" + (key_dir / "munge.key").string() +
           " --socket=" + socket_.string() + " --pid-file=" + (run_dir / "munged.pid").string() +
           " --log-file=" + (key_dir / "munged.log").string() +
           " --seed-file=" + (key_dir / "munged.seed").string()) != 0)
      return "munged did not start; " + Tail(key_dir / "munged.log");
    munged_ = ReadPid(run_dir / "munged.pid", 5);
    if (!munged_) return "munged wrote no pid file";
    if (!Until(5, [&] {
          return Sh("munge -n -S " + socket_.string() + " </dev/null | unmunge -S " +
                    socket_.string() + " >/dev/null 2>&1") == 0;
        }))
      return "munge credentials do not round-trip; " + Tail(key_dir / "munged.log");

    if (Sh("/usr/sbin/slurmctld -f " + conf_.string()) != 0)
      return "slurmctld did not start; " + Tail(dir / "slurmctld.log");
    slurmctld_ = ReadPid(dir / "slurmctld.pid", 5);
    if (Sh("/usr/sbin/slurmd -f " + conf_.string() + " -N localhost") != 0)
      return "slurmd did not start; " + Tail(dir / "slurmd.log");
    slurmd_ = ReadPid(dir / "slurmd.pid", 5);
    if (!slurmctld_ || !slurmd_) return "slurmctld/slurmd wrote no pid file";
    const fs::path state = dir / "sinfo.txt";
    if (!Until(20, [&] {
          return Sh("sinfo -h -N -o %T >" + state.string() + " 2>&1") == 0 &&
                 ReadFile(state).rfind("idle", 0) == 0;
        }))
      return "the node never became idle (sinfo: " + ReadFile(state) + "); " +
             Tail(dir / "slurmctld.log") + "; " + Tail(dir / "slurmd.log");
    return "";
  }

  void Stop() {
    if (slurmctld_ && Alive(slurmctld_)) {
      // Jobs first (their slurmstepd outlive slurmd), bounded.
      Sh("timeout 5 scancel --user=root >/dev/null 2>&1");
      Until(10, [&] {
        return Sh("timeout 5 squeue -h -o %i 2>/dev/null | grep -q .") != 0;
      });
      Sh("timeout 10 scontrol shutdown >/dev/null 2>&1");
    }
    Reap(slurmd_, 5, 10);
    Reap(slurmctld_, 5, 10);
    if (munged_ && Alive(munged_)) ::kill(munged_, SIGTERM);
    Reap(munged_, 3, 6);
    slurmd_ = slurmctld_ = munged_ = 0;
    ::unsetenv("SLURM_CONF");
  }

  std::vector<pid_t> pids() const { return {munged_, slurmctld_, slurmd_}; }

  template <typename F>
  static bool Until(double timeout_s, F done) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  fs::path dir_, conf_, socket_;
  pid_t munged_ = 0, slurmctld_ = 0, slurmd_ = 0;
};

class SlurmTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    testing_util::GenerateTinyDataset(dir_->path() / "data");
    spec_ = dir_->path() / "sweep.yaml";
    testing_util::WriteTinySweep(spec_, dir_->path() / "data", (dir_->path() / "unused").string(),
                                 "qualitative: false\n");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Spec() { return spec_.string(); }

  static TempDir* dir_;
  static fs::path spec_;
};
TempDir* SlurmTest::dir_ = nullptr;
fs::path SlurmTest::spec_;

// Polls the job folder until the merge job ended (bounded).
SweepJobStatus WaitForMerge(const fs::path& job_dir, double timeout_s) {
  SweepJobStatus st;
  LocalSlurm::Until(timeout_s, [&] {
    st = ReadSweepJobStatus(job_dir);
    return st.merge_state == "done" || st.merge_state == "failed";
  });
  return st;
}

TEST_F(SlurmTest, DryRunWritesTheJobFolderAndSubmitsNothing) {
  TempDir tmp;
  const auto r = RunJanus("-q sweep " + Spec() + " --slurm --dry-run --shards 3 --no-report " +
                          "--partition debug --time 00:10:00 --cpus-per-task 1 --mem 400M " +
                          "--sbatch-option=--nice=5 -o " + (tmp.path() / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("dry run"));
  const fs::path job = tmp.path() / "out/slurm";
  for (const char* f : {"sweep.yaml", "array.sbatch", "merge.sbatch", "submit.sh", "job.yaml"})
    EXPECT_TRUE(fs::exists(job / f)) << f;
  const std::string array = ReadFile(job / "array.sbatch");
  EXPECT_THAT(array, ::testing::HasSubstr("#SBATCH --array=0-2"));
  EXPECT_THAT(array, ::testing::HasSubstr("#SBATCH --partition=debug"));
  EXPECT_THAT(array, ::testing::HasSubstr("#SBATCH --time=00:10:00"));
  EXPECT_THAT(array, ::testing::HasSubstr("#SBATCH --mem=400M"));
  EXPECT_THAT(array, ::testing::HasSubstr("#SBATCH --nice=5"));
  EXPECT_THAT(array, ::testing::HasSubstr("--shard \"$i/3\" --no-merge --threads 1"));
  const std::string merge = ReadFile(job / "merge.sbatch");
  EXPECT_THAT(merge, ::testing::HasSubstr("#SBATCH --kill-on-invalid-dep=yes"));
  EXPECT_THAT(merge, ::testing::HasSubstr("--merge --no-report"));
  // The resolved sweep loads to the same sweep with absolute paths.
  const SweepSpec spec = LoadSweepSpec(job / "sweep.yaml");
  EXPECT_EQ(spec.output, tmp.path() / "out");
  EXPECT_TRUE(spec.dataset.is_absolute());
  EXPECT_EQ(PlanUnits(spec).size(), 4u);
  // The planning step extracted every traverse's features before any shard runs.
  EXPECT_TRUE(fs::exists(dir_->path() / "data/cache/features"));
  // Nothing submitted: every shard pending, nothing done.
  const SweepJobStatus st = ReadSweepJobStatus(job);
  ASSERT_EQ(st.shards.size(), 3u);
  EXPECT_EQ(st.units_total, 4);
  EXPECT_EQ(st.units_done, 0);
  for (const auto& s : st.shards) EXPECT_EQ(s.state, "pending");
  // Bad input is exit 2 without touching anything.
  EXPECT_EQ(RunJanus("-q sweep " + Spec() + " --slurm --shards -1 --dry-run").exit_code, 2);
  EXPECT_EQ(RunJanus("-q sweep --status " + tmp.path().string()).exit_code, 2);
}

TEST_F(SlurmTest, ShardsOnARealClusterMergeLikeALocalRunAndAFailedShardFailsTheMerge) {
  TempDir tmp;  // Outlives the cluster guard below.
  std::vector<pid_t> pids;
  {
    LocalSlurm slurm;
    const std::string why = slurm.Start(tmp.path() / "slurm");
    ASSERT_EQ(why, "") << "could not start a one-node Slurm cluster on localhost";
    pids = slurm.pids();

    const fs::path local = tmp.path() / "local", ok = tmp.path() / "ok", bad = tmp.path() / "bad";
    ASSERT_EQ(RunJanus("-q sweep --no-report --threads 1 " + Spec() + " -o " + local.string()).exit_code, 0);

    // 3 shards and the dependent merge.
    auto r = RunJanus("-q sweep " + Spec() + " --slurm --shards 3 --cpus-per-task 1 --no-report -o " +
                      ok.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, ::testing::HasSubstr("array job"));
    EXPECT_THAT(r.out, ::testing::HasSubstr("janus sweep --status"));
    // Failing shard 1 through the job scripts' fault injection (exported by sbatch).
    ::setenv("JANUS_SLURM_FAIL_SHARDS", "1", 1);
    r = RunJanus("-q sweep " + Spec() + " --slurm --shards 3 --cpus-per-task 1 --no-report -o " +
                 bad.string());
    ::unsetenv("JANUS_SLURM_FAIL_SHARDS");
    ASSERT_EQ(r.exit_code, 0) << r.err;

    SweepJobStatus st = WaitForMerge(ok / "slurm", 60);
    ASSERT_EQ(st.merge_state, "done") << st.Report() << Tail(ok / "slurm/logs/merge.out");
    EXPECT_EQ(st.units_done, 4);
    for (const auto& s : st.shards) EXPECT_EQ(s.state, "done") << st.Report();
    EXPECT_EQ(ReadFile(local / "results.sqlite"), ReadFile(ok / "results.sqlite"));
    EXPECT_EQ(ReadFile(local / "results.csv"), ReadFile(ok / "results.csv"));

    st = WaitForMerge(bad / "slurm", 60);
    EXPECT_EQ(st.merge_state, "failed") << st.Report();
    EXPECT_FALSE(fs::exists(bad / "results.sqlite"));
    EXPECT_FALSE(fs::exists(bad / "results.csv"));
    ASSERT_EQ(st.shards.size(), 3u);
    EXPECT_EQ(st.shards[1].state, "failed") << st.Report();
    EXPECT_EQ(st.shards[1].exit_code, 3);
    EXPECT_EQ(st.shards[0].state, "done");
    EXPECT_EQ(st.shards[2].state, "done");
    EXPECT_EQ(st.units_done, 3);
    const auto status = RunJanus("-q sweep --status " + (bad / "slurm").string());
    EXPECT_EQ(status.exit_code, 0);
    EXPECT_THAT(status.out, ::testing::HasSubstr("3/4 units done"));
    EXPECT_THAT(status.out, ::testing::HasSubstr("--resume"));

    // Resume resubmits only shard 1 and a new merge: then the results are whole.
    r = RunJanus("-q sweep --resume " + (bad / "slurm").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, ::testing::HasSubstr("(shards 1)"));
    st = WaitForMerge(bad / "slurm", 60);
    ASSERT_EQ(st.merge_state, "done") << st.Report() << Tail(bad / "slurm/logs/merge.out");
    EXPECT_EQ(ReadFile(local / "results.sqlite"), ReadFile(bad / "results.sqlite"));
  }
  // Every daemon this test started is gone.
  for (pid_t p : pids) EXPECT_FALSE(Alive(p)) << "daemon pid " << p << " still running";
}

}  // namespace
}  // namespace janus::experiments
