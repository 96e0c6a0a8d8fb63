#include <meshtie/base/memory_limit.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace meshtie
{
  namespace
  {
    /** At or above this many bytes a limit is none (v1 writes 2^63 - 4096). */
    constexpr double unlimited = 1152921504606846976.; // 2^60

    std::vector<std::string>
    split(const std::string &text, const char separator)
    {
      std::vector<std::string> parts;
      std::string              part;
      std::istringstream       in(text);
      while (std::getline(in, part, separator))
        parts.push_back(part);
      return parts;
    }

    bool
    contains(const std::vector<std::string> &list, const std::string &word)
    {
      for (const auto &w : list)
        if (w == word)
          return true;
      return false;
    }

    std::string
    gigabytes(const double bytes)
    {
      std::ostringstream o;
      o.precision(3);
      o << bytes / 1e9 << " GB";
      return o.str();
    }

    /** The first number of @p file, or -1 if it has none ("max"). */
    double
    read_number(const std::string &file)
    {
      std::ifstream in(file);
      double        value = -1;
      if (!(in >> value))
        return -1;
      return value;
    }

    /** The value of @p key in a "key value" file (memory.stat), or 0. */
    double
    read_key(const std::string &file, const std::string &key)
    {
      std::ifstream in(file);
      std::string   k;
      double        value;
      while (in >> k >> value)
        if (k == key)
          return value;
      return 0;
    }

    /** One cgroup hierarchy the process is in: its folder and mount point. */
    struct Group
    {
      std::string mount;  // where the hierarchy is mounted
      std::string folder; // the process's group in it (under mount)
      std::string path;   // as /proc/self/cgroup names it
    };

    /**
     * The process's group in the hierarchy of @p fstype (cgroup2, or cgroup
     * with the memory controller), or an empty mount if there is none.
     */
    Group
    find_group(const std::string &root, const bool v2)
    {
      Group         group;
      std::ifstream cgroups(root + "/proc/self/cgroup");
      std::string   line;
      bool          found = false;
      while (std::getline(cgroups, line))
        {
          // id:controllers:path (v2: 0::path)
          const std::size_t a = line.find(':');
          const std::size_t b = line.find(':', a + 1);
          if (a == std::string::npos || b == std::string::npos)
            continue;
          const std::string controllers = line.substr(a + 1, b - a - 1);
          if (v2 ? (line.substr(0, a) == "0" && controllers.empty()) :
                   contains(split(controllers, ','), "memory"))
            {
              group.path = line.substr(b + 1);
              found      = true;
              break;
            }
        }
      if (!found)
        return group;
      std::ifstream mounts(root + "/proc/self/mountinfo");
      while (std::getline(mounts, line))
        {
          // id parent major:minor root mount-point options ... - type source
          // super-options
          const std::size_t dash = line.find(" - ");
          if (dash == std::string::npos)
            continue;
          std::istringstream before(line.substr(0, dash));
          std::istringstream after(line.substr(dash + 3));
          std::string        id, parent, device, mount_root, mount_point;
          std::string        type, source, options;
          before >> id >> parent >> device >> mount_root >> mount_point;
          after >> type >> source >> options;
          if (v2 ?
                type != "cgroup2" :
                (type != "cgroup" || !contains(split(options, ','), "memory")))
            continue;
          group.mount = root + mount_point;
          // the path is relative to the hierarchy's root; the mount shows the
          // part under mount_root (a container sees its own group as "/")
          std::string relative = group.path;
          if (mount_root != "/" &&
              relative.compare(0, mount_root.size(), mount_root) == 0)
            relative = relative.substr(mount_root.size());
          else if (mount_root != "/" ||
                   relative.find("..") != std::string::npos)
            relative.clear();
          group.folder = group.mount + relative;
          while (group.folder.size() > group.mount.size() &&
                 group.folder.back() == '/')
            group.folder.pop_back();
          return group;
        }
      group.mount.clear();
      return group;
    }

    /**
     * The least limit less use over the group and its ancestors in the
     * hierarchy (v2 or v1), with its source; bytes 0 if none.
     */
    MemoryLimit
    cgroup_limit(const std::string &root, const bool v2)
    {
      MemoryLimit limit;
      const Group group = find_group(root, v2);
      if (group.mount.empty())
        return limit;
      const std::string max_file = v2 ? "memory.max" : "memory.limit_in_bytes";
      const std::string usage_file =
        v2 ? "memory.current" : "memory.usage_in_bytes";
      const std::string cache_key =
        v2 ? "inactive_file" : "total_inactive_file";
      std::string folder = group.folder;
      while (true)
        {
          const double max = read_number(folder + "/" + max_file);
          if (max > 0 && max < unlimited)
            {
              const double usage =
                std::max(0.,
                         read_number(folder + "/" + usage_file) -
                           read_key(folder + "/memory.stat", cache_key));
              const double free = std::max(0., max - usage);
              if (limit.bytes == 0 || free < limit.bytes)
                {
                  const std::string name = folder.size() > group.mount.size() ?
                                             folder.substr(group.mount.size()) :
                                             std::string("/");
                  limit.bytes            = free;
                  limit.source           = std::string("the cgroup ") +
                                 (v2 ? "v2" : "v1") + " limit of " + name +
                                 " (" + gigabytes(max) + ", " +
                                 gigabytes(usage) + " of it in use)";
                }
            }
          if (folder.size() <= group.mount.size())
            break;
          const std::size_t slash = folder.find_last_of('/');
          if (slash == std::string::npos || slash < group.mount.size())
            folder = group.mount;
          else
            folder = folder.substr(0, slash);
        }
      return limit;
    }

    /** A positive number of megabytes in @p text, or 0. */
    double
    megabytes(const char *text)
    {
      if (text == nullptr)
        return 0;
      char        *end   = nullptr;
      const double value = std::strtod(text, &end);
      // SLURM writes plain megabytes; a unit letter is accepted as such
      if (end == text || value <= 0)
        return 0;
      switch (*end)
        {
          case '\0':
          case 'M':
          case 'm':
            return value * 1048576.;
          case 'G':
          case 'g':
            return value * 1073741824.;
          case 'T':
          case 't':
            return value * 1099511627776.;
          case 'K':
          case 'k':
            return value * 1024.;
          default:
            return 0;
        }
    }

    /** What SLURM granted the job on this node, bytes 0 if nothing. */
    MemoryLimit
    slurm_limit(const std::function<const char *(const char *)> &environment,
                const double                                     already_used)
    {
      MemoryLimit limit;
      if (environment("SLURM_JOB_ID") == nullptr)
        return limit;
      const char *per_node = environment("SLURM_MEM_PER_NODE");
      const char *per_cpu  = environment("SLURM_MEM_PER_CPU");
      if (megabytes(per_node) > 0)
        {
          limit.bytes  = megabytes(per_node);
          limit.source = std::string("SLURM's --mem (SLURM_MEM_PER_NODE = ") +
                         per_node + " MB)";
        }
      else if (megabytes(per_cpu) > 0)
        {
          const char *cpus_text = environment("SLURM_CPUS_ON_NODE");
          const long cpus = cpus_text ? std::strtol(cpus_text, nullptr, 10) : 0;
          if (cpus > 0)
            {
              limit.bytes = megabytes(per_cpu) * static_cast<double>(cpus);
              limit.source =
                std::string("SLURM's --mem-per-cpu (SLURM_MEM_PER_CPU = ") +
                per_cpu + " MB x SLURM_CPUS_ON_NODE = " + cpus_text + ")";
            }
        }
      if (limit.bytes > 0 && already_used > 0)
        {
          limit.source += ", less " + gigabytes(already_used) +
                          " the job's ranks on the node hold";
          limit.bytes = std::max(1., limit.bytes - already_used);
        }
      return limit;
    }

    void
    take_least(MemoryLimit &least, const MemoryLimit &other)
    {
      if (other.bytes > 0 && (least.bytes == 0 || other.bytes < least.bytes))
        least = other;
    }
  } // namespace

  MemoryLimit
  node_memory_limit(
    const std::string                                   &root,
    const std::function<const char *(const char *name)> &environment,
    const double                                         already_used)
  {
    MemoryLimit   least;
    std::ifstream meminfo(root + "/proc/meminfo");
    std::string   key;
    double        value;
    std::string   unit;
    while (meminfo >> key >> value >> unit)
      if (key == "MemAvailable:" && value > 0)
        {
          least.bytes  = value * 1024.;
          least.source = "MemAvailable of the node";
        }
    take_least(least, cgroup_limit(root, true));
    take_least(least, cgroup_limit(root, false));
    take_least(least, slurm_limit(environment, already_used));
    return least;
  }

  MemoryLimit
  node_memory_limit(const double already_used)
  {
    return node_memory_limit(
      "",
      [](const char *name) -> const char * { return std::getenv(name); },
      already_used);
  }

  double
  resident_bytes()
  {
    std::ifstream in("/proc/self/status");
    std::string   key;
    while (in >> key)
      {
        if (key == "VmRSS:")
          {
            double kilobytes = 0;
            in >> kilobytes;
            return kilobytes * 1024.;
          }
        std::getline(in, key);
      }
    return 0;
  }
} // namespace meshtie
