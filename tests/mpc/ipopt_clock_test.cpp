// Ipopt's task timing reads Ferro's clock, not getrusage (mpc/src/realtime_shooting.cpp): the
// symbols Ipopt's own calls resolve to are the program's, and they read the monotonic clock.

#include <dlfcn.h>

#include <chrono>

#include <gtest/gtest.h>

#include <IpUtils.hpp>

namespace ferro::mpc {
namespace {

using Clock = Ipopt::Number (*)();

/// What a call from inside libipopt (through its PLT) resolves to: the first definition in the
/// process's global scope.
Clock resolvedForIpopt(const char* symbol) { return reinterpret_cast<Clock>(::dlsym(RTLD_DEFAULT, symbol)); }

TEST(IpoptClockTest, IpoptsOwnTimingCallsResolveToTheProgramsClock) {
  const Clock cpu = resolvedForIpopt("_ZN5Ipopt7CpuTimeEv");
  const Clock sys = resolvedForIpopt("_ZN5Ipopt7SysTimeEv");
  ASSERT_NE(cpu, nullptr);
  ASSERT_NE(sys, nullptr);
  EXPECT_EQ(cpu, &Ipopt::CpuTime) << "libipopt's own CpuTime (getrusage) would be called";
  EXPECT_EQ(sys, &Ipopt::SysTime);
  // The monotonic clock, to the microsecond; no system time.
  const double steady_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(cpu(), steady_s, 1e-3);
  EXPECT_EQ(sys(), 0.0);
}

}  // namespace
}  // namespace ferro::mpc
