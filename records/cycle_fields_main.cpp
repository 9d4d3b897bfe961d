// qrecover-cycle-fields [FILE]: the cycle record's field table in markdown (records/
// CycleFieldsDoc.hpp), into FILE or onto stdout. The build writes build/docs/cycle-fields.md.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "records/CycleFieldsDoc.hpp"

int main(int argc, char** argv) {
  if (argc > 2) {
    std::fprintf(stderr, "usage: qrecover-cycle-fields [FILE]\n");
    return 2;
  }
  const std::string table = qrecover::daemon::fields::cycleFieldsMarkdown();
  if (argc == 1) {
    std::cout << table;
    return std::cout ? 0 : 1;
  }
  std::ofstream out(argv[1]);
  out << table;
  out.close();
  if (!out) {
    std::fprintf(stderr, "qrecover-cycle-fields: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
