// Catch2 main for every test binary. Randomized tests take their seed and count from the
// environment (VFIX_SEED, VFIX_COUNT; see support/seed.hpp).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) { return Catch::Session().run(argc, argv); }
