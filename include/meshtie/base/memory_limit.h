/**
 * The memory a node can give a run, as a batch job sees it: the node's
 * MemAvailable, the limit of the control group the process runs in (what a
 * scheduler such as SLURM enforces with ConstrainRAMSpace, or a container
 * runtime) and the memory SLURM granted the job (--mem, --mem-per-cpu). The
 * least of them is what the memory check holds a scene against, and its
 * source is named in the check's messages.
 */
#ifndef meshtie_base_memory_limit_h
#define meshtie_base_memory_limit_h

#include <functional>
#include <string>

namespace meshtie
{
  /** Bytes available on one node and where the figure came from. */
  struct MemoryLimit
  {
    /** 0: nothing known. */
    double bytes = 0;
    /** "MemAvailable of the node", "the cgroup v2 limit of /slurm/job_12
     * (4 GB, 0.1 GB in use)", "SLURM_MEM_PER_CPU = 2000 MB x 2 CPUs". */
    std::string source;
  };

  /**
   * The least of: MemAvailable of /proc/meminfo; for the cgroup of this
   * process (/proc/self/cgroup, mounted where /proc/self/mountinfo says; v2
   * memory.max, v1 memory.limit_in_bytes) and each of its ancestors up to
   * the mount point, the limit less what the group uses beyond its
   * reclaimable page cache (memory.current or memory.usage_in_bytes, less
   * inactive_file of memory.stat); and with SLURM_JOB_ID set,
   * SLURM_MEM_PER_NODE MB, or SLURM_MEM_PER_CPU MB times SLURM_CPUS_ON_NODE,
   * less @p already_used (what the job's processes on the node hold: SLURM
   * counts it, MemAvailable and the cgroup's usage have it already). Limits
   * of 2^60 bytes or more, and "max", are no limit; a limit used up leaves 1
   * byte (bytes 0 means that nothing is known).
   *
   * @p root prefixes every path read ("" on a machine, a fake tree in a
   * test); @p environment reads a variable (std::getenv on a machine).
   */
  MemoryLimit
  node_memory_limit(
    const std::string                                   &root,
    const std::function<const char *(const char *name)> &environment,
    const double                                         already_used = 0);

  /** node_memory_limit("", std::getenv, @p already_used). */
  MemoryLimit
  node_memory_limit(const double already_used);

  /** This process's resident memory (VmRSS of /proc/self/status), bytes. */
  double
  resident_bytes();
} // namespace meshtie

#endif
