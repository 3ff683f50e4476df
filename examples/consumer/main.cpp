// Smallest scenelab user: builds an Energy, checks it, and prints the library version and the
// office label set. Built against an installed scenelab and against a build tree by
// tests/package/consumer_test.cmake.
#include <iostream>

#include <scenelab/core/energy.hpp>
#include <scenelab/core/label_set.hpp>
#include <scenelab/core/version.hpp>
#include <scenelab/version.hpp>

int main() {
  scenelab::Energy energy(2, 3, {{0, 1}, {1, 0}});
  energy.unary(0, 1) = 1.0;
  energy.pair(0, 1, 2) = 0.5;
  std::string reason;
  if (!scenelab::is_valid_energy(energy, &reason)) {
    std::cerr << "invalid energy: " << reason << "\n";
    return 1;
  }
  std::cout << "scenelab " << scenelab::version() << " (headers " << SCENELAB_VERSION_STRING
            << "), office classes: " << scenelab::LabelSet::office().size()
            << ", f = " << energy.evaluate(std::vector<int>{1, 2}) << "\n";
  return 0;
}
