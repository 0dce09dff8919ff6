// granular-trajectory-compare: two trajectories bit for bit (ctest/README.md).
//   granular-trajectory-compare A B [GROUP...]   the same datasets, attributes, types, shapes and
//                                                bytes under each GROUP (default /particles and
//                                                /observables): exit 0; any difference, "not
//                                                comparable" included: exit 1, the first one
//                                                printed; a file that cannot be read: exit 2
//   granular-trajectory-compare --drop-last-frame FILE
//                                                shortens every dataset growing with the frames
//                                                by one frame (the mutation twins of the tests)
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "granular_trajectory/compare.hpp"
#include "granular_trajectory/input_error.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() == 2 && args[0] == "--drop-last-frame") {
      granular::h5md::drop_last_frame(args[1]);
      std::cout << args[1] << ": last frame dropped\n";
      return 0;
    }
    if (args.size() < 2) {
      std::cerr << "usage: granular-trajectory-compare A B [GROUP...] | --drop-last-frame FILE\n";
      return 2;
    }
    std::vector<std::string> groups(args.begin() + 2, args.end());
    if (groups.empty()) groups = {"/particles", "/observables"};
    const std::string difference = granular::h5md::first_difference(args[0], args[1], groups);
    if (!difference.empty()) {
      std::cout << "differ: " << difference << '\n';
      return 1;
    }
    std::cout << "identical:";
    for (const std::string& g : groups) std::cout << ' ' << g;
    std::cout << '\n';
    return 0;
  } catch (const granular::InputError& e) {
    std::cerr << "granular-trajectory-compare: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "granular-trajectory-compare: " << e.what() << '\n';
    return 2;
  }
}
