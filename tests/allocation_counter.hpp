#pragma once
// Counts every operator new in the test binary (test_flight), so that tests
// can assert that real-time code allocates nothing.
namespace hfc::testing {
long allocations();
}
