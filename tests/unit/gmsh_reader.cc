// meshtie's gmsh reader (scene/gmsh_high_order.h) on tiny files written
// here: a hex27 in format 2.2 and 4.1 is lowered to a hex8 with its 27
// nodes kept in gmsh's order, and so is a binary file (converted by the
// gmsh library); third-order elements and elements with unknown nodes are
// refused with meshtie's words, and so are broken counts, duplicate node
// tags, parametric nodes, a format version gmsh does not write, a broken
// binary file and gzip. A file is read once per run (check_gmsh_file_once)
// and lowered per body: an entity in two physical groups takes the one the
// body uses, in format 4.1 ($Entities) and 2.2 (an element written twice).

#include <meshtie/base/exceptions.h>
#include <meshtie/scene/gmsh_reader.h>

#include <fstream>
#include <sstream>

#include "check.h"

using namespace meshtie;

namespace
{
  std::string
  nodes_22(const unsigned int n)
  {
    std::ostringstream o;
    o << "$Nodes\n" << n << '\n';
    for (unsigned int k = 1; k <= n; ++k)
      o << k << ' ' << 0.5 * k << ' ' << -1. * k << ' ' << 2 << '\n';
    o << "$EndNodes\n";
    return o.str();
  }

  std::string
  element_22(const int type, const unsigned int n_nodes)
  {
    std::ostringstream o;
    o << "$Elements\n1\n1 " << type << " 2 7 1";
    for (unsigned int k = 1; k <= n_nodes; ++k)
      o << ' ' << k;
    o << "\n$EndElements\n";
    return o.str();
  }

  void
  write(const std::string &name, const std::string &text)
  {
    std::ofstream(name) << text;
  }

  void
  refused(const std::string &name,
          const std::string &text,
          const std::string &expect,
          const std::string &what)
  {
    write(name, text);
    try
      {
        read_gmsh_file(name, "Body 'b'");
      }
    catch (const InputError &e)
      {
        const std::string m = e.what();
        std::cout << "  message: " << m << '\n';
        unit::check(m.find(expect) != std::string::npos &&
                      m.find("Body 'b'") != std::string::npos,
                    what + " is refused, naming the body and saying why");
        return;
      }
    unit::check(false, what + " is refused");
  }
} // namespace

int
main()
{
  const std::string header = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  write("hex27.msh", header + nodes_22(27) + element_22(12, 27));
  const GmshFile f = read_gmsh_file("hex27.msh", "Body 'b'");
  unit::check(f.high_order_hexes.size() == 1 &&
                f.high_order_hexes[0].size() == 27 && f.hex_types[0] == 12,
              "format 2.2: one hex27 with 27 nodes");
  bool order = true;
  for (unsigned int k = 0; k < 27; ++k)
    order = order && f.high_order_hexes[0][k] ==
                       Point<3>(0.5 * (k + 1), -1. * (k + 1), 2);
  unit::check(order, "its nodes in the file's order");
  unit::check(f.first_order_text.find("1 5 2 7 1 1 2 3 4 5 6 7 8\n") !=
                std::string::npos,
              "lowered to a hex8 (type 5) of its eight corners, tags kept");

  // the same element in format 4.1 (one entity block of nodes, one of elements)
  {
    std::ostringstream o;
    o << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 27 1 27\n3 1 0 27\n";
    for (unsigned int k = 1; k <= 27; ++k)
      o << k << '\n';
    for (unsigned int k = 1; k <= 27; ++k)
      o << 0.5 * k << ' ' << -1. * k << ' ' << 2 << '\n';
    o << "$EndNodes\n$Elements\n1 1 1 1\n3 1 12 1\n1";
    for (unsigned int k = 1; k <= 27; ++k)
      o << ' ' << k;
    o << "\n$EndElements\n";
    write("hex27_41.msh", o.str());
    const GmshFile g = read_gmsh_file("hex27_41.msh", "Body 'b'");
    unit::check(g.high_order_hexes.size() == 1 &&
                  g.high_order_hexes[0] == f.high_order_hexes[0],
                "format 4.1: the same element and nodes");
    unit::check(g.first_order_text.find("3 1 5 1\n1 1 2 3 4 5 6 7 8\n") !=
                  std::string::npos,
                "format 4.1: lowered to a block of hex8");
  }

  refused("hex64.msh",
          header + nodes_22(64) + element_22(92, 64),
          "third or higher order",
          "a third-order hexahedron");
  // a binary file (format 2.2) is read through the gmsh library: the same
  // element and nodes as the ASCII one
  {
    std::ostringstream o;
    const auto         put = [&o](const auto x) {
      o.write(reinterpret_cast<const char *>(&x), sizeof(x));
    };
    o << "$MeshFormat\n2.2 1 8\n";
    put(int(1));
    o << "\n$EndMeshFormat\n$Nodes\n27\n";
    for (int k = 1; k <= 27; ++k)
      {
        put(k);
        put(0.5 * k);
        put(-1. * k);
        put(2.);
      }
    o << "\n$EndNodes\n$Elements\n1\n";
    for (const int header : {12, 1, 2}) // hex27, one element, two tags
      put(header);
    for (const int value : {1, 7, 1}) // tag, physical, elementary
      put(value);
    for (int k = 1; k <= 27; ++k)
      put(k);
    o << "\n$EndElements\n";
    write("hex27_binary.msh", o.str());
    const GmshFile b = read_gmsh_file("hex27_binary.msh", "Body 'b'");
    unit::check(
      b.high_order_hexes.size() == 1 &&
        b.high_order_hexes[0] == f.high_order_hexes[0],
      "a binary file (through the gmsh library): the same element and nodes");
  }
  refused(
    "binary_cut.msh",
    "$MeshFormat\n2.2 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n$Nodes\n27\n\x01\x02",
    "the gmsh library",
    "a binary file cut short");
  refused("missing.msh",
          header + nodes_22(26) + element_22(12, 27),
          "node 27",
          "an element with an unknown node");
  refused("short.msh",
          header + "$Nodes\n5\n1 0 0 0\n",
          "cut short",
          "a file cut short");

  // broken counts (issue #28: they were reported as out of memory, or took
  // minutes): refused by meshtie with the line, before any allocation
  refused("negative.msh",
          header + "$Nodes\n-27\n$EndNodes\n",
          "node count of $Nodes is -27",
          "a negative node count");
  refused("huge.msh",
          header + "$Nodes\n1e12\n1 0 0 0\n$EndNodes\n",
          "node count of $Nodes is 1e+12",
          "a node count of 1e12 in a short file");
  refused("tags.msh",
          header + nodes_22(8) +
            "$Elements\n1\n1 5 -1 1 2 3 4 5 6 7 8\n$EndElements\n",
          "tag count of element line",
          "an element line with -1 tags");
  refused("twice.msh",
          header + "$Nodes\n2\n1 0 0 0\n1 1 0 0\n$EndNodes\n",
          "node 1 is defined twice",
          "a node tag defined twice");
  {
    // format 4.1: a header that undercounts its block (deal.II wrote past
    // its array), parametric coordinates (-save_parametric), version 4.0
    const std::string h41   = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    std::string       block = "3 1 0 2\n1\n2\n0 0 0\n1 0 0\n$EndNodes\n";
    refused("under.msh",
            h41 + "$Nodes\n1 1 1 2\n" + block,
            "more nodes than the $Nodes header",
            "a $Nodes header that undercounts its block");
    refused("over.msh",
            h41 + "$Nodes\n1 3 1 3\n" + block,
            "hold 2 nodes, but the $Nodes header",
            "a $Nodes header that overcounts its block");
    refused("range.msh",
            h41 + "$Nodes\n1 2 1 1\n" + block,
            "outside the range",
            "a node tag outside the header's range");
    refused(
      "parametric.msh",
      h41 +
        "$Nodes\n1 2 1 2\n3 1 1 2\n1\n2\n0 0 0 0 0 0\n1 0 0 0 0 0\n$EndNodes\n",
      "parametric coordinates",
      "a node block with parametric coordinates");
    refused("v45.msh",
            "$MeshFormat\n4.5 0 8\n$EndMeshFormat\n",
            "which gmsh does not write",
            "format 4.5");
    refused("elements.msh",
            h41 + "$Nodes\n1 2 1 2\n" + block +
              "$Elements\n1 2 1 2\n3 1 5 1\n1 1 2 1 2 1 2 1 2\n$EndElements\n",
            "hold 1 elements, but the $Elements header",
            "an $Elements header that overcounts");
  }
  // a first-order element with a corner that is not a node (deal.II's reader
  // crashed), and a section left open (deal.II's reader hung)
  refused("corner.msh",
          header + nodes_22(8) +
            "$Elements\n1\n1 5 2 1 1 1 2 3 4 5 6 7 0\n$EndElements\n",
          "refers to node 0",
          "a hexahedron with an unknown corner");
  refused("open.msh",
          header + "$PhysicalNames\n1\n3 1 \"a\"\n$EndMeshFormat\n" +
            nodes_22(8),
          "closes no open section; $PhysicalNames",
          "a section closed by the wrong $End");
  refused("unclosed.msh",
          header + "$PhysicalNames\n1\n3 1 \"a\"\n" + nodes_22(8),
          "is not closed by $EndPhysicalNames",
          "a section that is never closed");
  // tags and node references deal.II's reader cannot hold in an int (an
  // element tag of 1e20 made it write past its arrays: a crash the fuzz found)
  refused(
    "bigtag.msh",
    header + nodes_22(8) +
      "$Elements\n1\n99999999999999999999 5 2 1 1 1 2 3 4 5 6 7 8\n$EndElements\n",
    "are whole numbers from 0 to 2147483647",
    "an element tag of 1e20");
  refused("bignode.msh",
          header + "$Nodes\n1\n1e20 0 0 0\n$EndNodes\n",
          "are whole numbers from 0 to 2147483647",
          "a node tag of 1e20");
  refused("bigref.msh",
          header + nodes_22(8) +
            "$Elements\n1\n1 5 2 1 1 1 2 3 4 5 6 7 3000000000\n$EndElements\n",
          "are whole numbers from 0 to 2147483647",
          "a node reference of 3e9");
  // a word in a line of numbers that is not a whole finite number: the
  // line's numbers up to it were read and deal.II's reader then took the
  // word for the next line (a crash the fuzz found: '1\xc3\xb7' for '1')
  refused("garbage.msh",
          header + "$Nodes\n1\n1 0 0 1\xc3\xb7\n$EndNodes\n",
          "has '1\xc3\xb7' where a finite number belongs",
          "a coordinate followed by junk bytes");
  refused("infinite.msh",
          header + "$Nodes\n1\n1 0 1e999 0\n$EndNodes\n",
          "has '1e999' where a finite number belongs",
          "a coordinate beyond double precision");
  refused("nan.msh",
          header + "$Nodes\n1\n1 nan 0 0\n$EndNodes\n",
          "has 'nan' where a finite number belongs",
          "a NaN coordinate");
  // a gzip-compressed file
  refused("gzip.msh",
          std::string("\x1f\x8b\x08\x00", 4) + "rest",
          "gzip-compressed",
          "a gzip-compressed file");
  // read once: the same file twice is one reading; written again, read again
  {
    const auto a = check_gmsh_file_once("hex27.msh", "Body 'b'");
    const auto b = check_gmsh_file_once("hex27.msh", "Body 'c'");
    unit::check(
      a == b,
      "a file read once: the second body shares the first one's reading");
    write("hex27.msh",
          header + "$Comments\nwritten again\n$EndComments\n" + nodes_22(27) +
            element_22(12, 27));
    const auto c = check_gmsh_file_once("hex27.msh", "Body 'b'");
    unit::check(c != a && lower_gmsh_file(*c, "Body 'b'", GmshGroups())
                              .first_order_text.find("written again") !=
                            std::string::npos,
                "a file written again is read again");
  }
  // an entity in two physical surfaces (5 and 6): each body reads it with
  // the one it uses, from one reading; both used by one body are refused
  {
    std::ostringstream o;
    o << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 1\n"
      << "1 0 0 0 1 1 0 2 5 6 0\n1 0 0 0 1 1 1 1 7 0\n$EndEntities\n"
      << "$Nodes\n1 8 1 8\n3 1 0 8\n";
    for (unsigned int k = 1; k <= 8; ++k)
      o << k << '\n';
    for (unsigned int k = 1; k <= 8; ++k)
      o << (k - 1) % 2 << ' ' << ((k - 1) / 2) % 2 << ' ' << (k - 1) / 4
        << '\n';
    o << "$EndNodes\n$Elements\n2 2 1 2\n2 1 3 1\n1 1 2 4 3\n3 1 5 1\n2 1 2 4 3 5 6 8 7\n"
      << "$EndElements\n";
    write("two_groups_41.msh", o.str());
    const auto checked = check_gmsh_file_once("two_groups_41.msh", "Body 'b'");
    GmshGroups five, six, both;
    five.surfaces     = {5};
    six.surfaces      = {6};
    both.surfaces     = {5, 6};
    const GmshFile f5 = lower_gmsh_file(*checked, "Body 'b'", five);
    const GmshFile f6 = lower_gmsh_file(*checked, "Body 'c'", six);
    unit::check(
      f5.first_order_text.find("1 0 0 0 1 1 0 1 5 0\n") != std::string::npos &&
        f6.first_order_text.find("1 0 0 0 1 1 0 1 6 0\n") !=
          std::string::npos &&
        f5.choices == std::vector<int>{5} && f6.choices == std::vector<int>{6},
      "format 4.1: a surface in two groups is read with each body's own");
    try
      {
        lower_gmsh_file(*checked, "Body 'd'", both);
        unit::check(
          false,
          "format 4.1: two groups of one body on one surface are refused");
      }
    catch (const InputError &e)
      {
        std::cout << "  message: " << e.what() << '\n';
        unit::check(
          std::string(e.what()).find("physical surfaces tag 5 and tag 6") !=
            std::string::npos,
          "format 4.1: two groups of one body on one surface are refused");
      }
  }
  {
    // format 2.2 writes such an element once per group: one copy kept
    write(
      "two_groups_22.msh",
      header + nodes_22(8) +
        "$Elements\n3\n1 3 2 5 1 1 2 4 3\n2 3 2 6 1 1 2 4 3\n3 5 2 7 1 1 2 4 3 5 6 8 7\n"
        "$EndElements\n");
    const auto checked = check_gmsh_file_once("two_groups_22.msh", "Body 'b'");
    GmshGroups six;
    six.surfaces      = {6};
    const GmshFile f6 = lower_gmsh_file(*checked, "Body 'b'", six);
    const GmshFile f  = lower_gmsh_file(*checked, "Body 'c'", GmshGroups());
    unit::check(
      f6.first_order_text.find("$Elements\n2\n2 3 2 6 1 1 2 4 3\n3 5") !=
          std::string::npos &&
        f.first_order_text.find("$Elements\n2\n1 3 2 5 1 1 2 4 3\n3 5") !=
          std::string::npos,
      "format 2.2: of an element written twice the copy of the body's group is kept "
      "(the first where the body uses neither)");
  }
  return unit::finish();
}
