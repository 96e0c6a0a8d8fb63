// The memory a node gives a batch job (base/memory_limit.h), read from fake
// /proc and /sys trees: MemAvailable alone; a SLURM job's cgroup v2 group under
// limited ancestors (the least limit less use, the page cache not counted as
// use); cgroup v1 as on this machine (a memory hierarchy of its own, the
// parent unlimited at 2^63 - 4096); a container whose group is the mount's
// root; a hybrid layout (v2 without the memory controller beside v1); SLURM's
// --mem and --mem-per-cpu, ignored outside a job; nothing readable at all.

#include <meshtie/base/memory_limit.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "check.h"

using namespace meshtie;
namespace fs = std::filesystem;

namespace
{
  fs::path top;

  void
  write(const std::string &tree,
        const std::string &file,
        const std::string &text)
  {
    const fs::path path = top / tree / file.substr(1);
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }

  std::map<std::string, std::string> environment;

  const char *
  lookup(const char *name)
  {
    const auto it = environment.find(name);
    return it == environment.end() ? nullptr : it->second.c_str();
  }

  MemoryLimit
  limit_of(const std::string &tree)
  {
    const MemoryLimit l = node_memory_limit((top / tree).string(), lookup);
    std::cout << tree << ": " << l.bytes << " bytes (" << l.source << ")\n";
    return l;
  }

  const std::string meminfo = "MemTotal:       16000000 kB\n"
                              "MemFree:         1000000 kB\n"
                              "MemAvailable:    8000000 kB\n";
} // namespace

int
main()
{
  char name[] = "/tmp/meshtie_memory_limit_XXXXXX";
  top         = mkdtemp(name);

  // the node alone
  write("node", "/proc/meminfo", meminfo);
  write("node", "/proc/self/cgroup", "0::/\n");
  write("node",
        "/proc/self/mountinfo",
        "25 1 0:23 / /sys/fs/cgroup rw - cgroup2 cgroup2 rw\n");
  write("node", "/sys/fs/cgroup/memory.max", "max\n");
  {
    const MemoryLimit l = limit_of("node");
    unit::check(l.bytes == 8000000 * 1024. &&
                  l.source == "MemAvailable of the node",
                "MemAvailable of /proc/meminfo, an unlimited root group");
  }

  // a SLURM job step under cgroup v2: the job's group is the least
  const std::string job = "/sys/fs/cgroup/system.slice/slurmstepd.scope/job_12";
  write("v2", "/proc/meminfo", meminfo);
  write("v2",
        "/proc/self/cgroup",
        "0::/system.slice/slurmstepd.scope/job_12/step_0/user/task_0\n");
  write("v2",
        "/proc/self/mountinfo",
        "22 1 8:1 / / rw - ext4 /dev/sda1 rw\n"
        "25 22 0:23 / /sys/fs/cgroup rw,nosuid - cgroup2 cgroup2 rw\n");
  write("v2", job + "/step_0/user/task_0/memory.max", "max\n");
  write("v2", job + "/step_0/memory.max", "max\n");
  write("v2", job + "/memory.max", "4000000000\n");
  write("v2", job + "/memory.current", "1000000000\n");
  write("v2",
        job + "/memory.stat",
        "anon 400000000\ninactive_file 500000000\n");
  write("v2", "/sys/fs/cgroup/system.slice/memory.max", "6000000000\n");
  write("v2", "/sys/fs/cgroup/system.slice/memory.current", "1000000000\n");
  {
    const MemoryLimit l = limit_of("v2");
    unit::check(l.bytes == 3.5e9,
                "v2: the job's 4 GB less 0.5 GB used beyond the cache");
    unit::check(l.source.find("cgroup v2") != std::string::npos &&
                  l.source.find("/system.slice/slurmstepd.scope/job_12 ") !=
                    std::string::npos,
                "v2: the source names the job's group");
  }

  // cgroup v1 as on this machine: its own memory hierarchy
  write("v1", "/proc/meminfo", meminfo);
  write("v1",
        "/proc/self/cgroup",
        "5:devices:/\n4:memory:/process_api/0dc1\n3:cpuset:/\n0::/\n");
  write("v1",
        "/proc/self/mountinfo",
        "36 27 0:32 / /sys/fs/cgroup rw - tmpfs tmpfs rw,mode=755\n"
        "37 36 0:33 / /sys/fs/cgroup/cpu rw - cgroup cgroup rw,cpu\n"
        "40 36 0:36 / /sys/fs/cgroup/memory rw - cgroup cgroup rw,memory\n"
        "46 36 0:42 / /sys/fs/cgroup/unified rw - cgroup2 cgroup2 rw\n");
  write("v1",
        "/sys/fs/cgroup/memory/process_api/0dc1/memory.limit_in_bytes",
        "2000000000\n");
  write("v1",
        "/sys/fs/cgroup/memory/process_api/0dc1/memory.usage_in_bytes",
        "500000000\n");
  write("v1",
        "/sys/fs/cgroup/memory/process_api/0dc1/memory.stat",
        "cache 1\ntotal_inactive_file 100000000\n");
  write("v1",
        "/sys/fs/cgroup/memory/process_api/memory.limit_in_bytes",
        "9223372036854771712\n");
  write("v1",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
        "9223372036854771712\n");
  {
    const MemoryLimit l = limit_of("v1");
    unit::check(l.bytes == 1.6e9 &&
                  l.source.find("cgroup v1 limit of "
                                "/process_api/0dc1") != std::string::npos,
                "v1 (hybrid: the v2 mount has no memory controller): 2 GB less "
                "0.4 GB, 2^63 - 4096 is no limit");
  }

  // a container: its group is the root of what it has mounted
  write("container", "/proc/meminfo", meminfo);
  write("container", "/proc/self/cgroup", "0::/docker/abc\n");
  write("container",
        "/proc/self/mountinfo",
        "25 1 0:23 /docker/abc /sys/fs/cgroup ro - cgroup2 cgroup2 rw\n");
  write("container", "/sys/fs/cgroup/memory.max", "1000000000\n");
  write("container", "/sys/fs/cgroup/memory.current", "0\n");
  {
    const MemoryLimit l = limit_of("container");
    unit::check(l.bytes == 1e9 &&
                  l.source.find("limit of / ") != std::string::npos,
                "a container: the limit at the mount point");
  }

  // SLURM's grants, only inside a job
  environment = {{"SLURM_MEM_PER_CPU", "1000"}, {"SLURM_CPUS_ON_NODE", "2"}};
  unit::check(limit_of("node").bytes == 8000000 * 1024.,
              "SLURM_MEM_PER_CPU without SLURM_JOB_ID is ignored");
  environment["SLURM_JOB_ID"] = "77";
  {
    const MemoryLimit l = limit_of("node");
    unit::check(l.bytes == 2000 * 1048576. &&
                  l.source.find("--mem-per-cpu") != std::string::npos,
                "--mem-per-cpu 1000 on 2 CPUs: 2000 MB");
  }
  environment["SLURM_MEM_PER_NODE"] = "500";
  {
    const MemoryLimit l = limit_of("v2");
    unit::check(l.bytes == 500 * 1048576. &&
                  l.source.find("SLURM_MEM_PER_NODE = 500") !=
                    std::string::npos,
                "--mem 500 (below the cgroup's 3.5 GB): 500 MB");
  }
  {
    const MemoryLimit l = node_memory_limit((top / "v2").string(), lookup, 1e8);
    std::cout << "v2 with 0.1 GB in use: " << l.bytes << " bytes (" << l.source
              << ")\n";
    unit::check(l.bytes == 500 * 1048576. - 1e8 &&
                  l.source.find("less 0.1 GB") != std::string::npos,
                "--mem 500 less 0.1 GB the ranks hold");
    unit::check(node_memory_limit((top / "v2").string(), lookup, 1e9).bytes ==
                  1,
                "--mem 500 used up by 1 GB: 1 byte left (not 'unknown')");
  }
  environment["SLURM_MEM_PER_NODE"] = "0";
  environment["SLURM_MEM_PER_CPU"]  = "garbage";
  unit::check(limit_of("v2").bytes == 3.5e9,
              "SLURM values that are no grant are ignored");
  environment.clear();

  // nothing to read
  unit::check(limit_of("nothing").bytes == 0, "no files: nothing known");

  fs::remove_all(top);
  return unit::finish();
}
