#include "app/runtime/rt_setup.hpp"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>

namespace omav::runtime {
namespace {

// A fake OS that refuses SCHED_FIFO, affinity and mlockall, recording what was asked.
int g_last_policy = -1;
int g_sched_calls = 0;
int refuse_fifo(pthread_t, int policy, const sched_param*) {
  ++g_sched_calls;
  g_last_policy = policy;
  return policy == SCHED_FIFO ? EPERM : 0;
}
int refuse_affinity(pthread_t, std::size_t, const cpu_set_t*) { return EINVAL; }
int refuse_lock(int) {
  errno = ENOMEM;
  return -1;
}
int grant_sched(pthread_t, int policy, const sched_param*) {
  g_last_policy = policy;
  return 0;
}
int grant_affinity(pthread_t, std::size_t, const cpu_set_t*) { return 0; }
int grant_lock(int) { return 0; }

TEST(RtSetup, RefusedFifoFallsBackToSchedOtherWithAClearWarning) {
  g_sched_calls = 0;
  const RtOs os{&refuse_fifo, &grant_affinity, &grant_lock};
  ThreadRtParams p;
  p.fifo = true;
  p.priority = 80;
  p.cpu = -1;
  p.prefault_stack_bytes = 0;
  const ThreadRtReport r = setup_this_thread("alloc", p, os);
  EXPECT_TRUE(r.fifo_requested);
  EXPECT_FALSE(r.fifo_active);
  EXPECT_EQ(g_sched_calls, 2);             // FIFO tried, then SCHED_OTHER set explicitly
  EXPECT_EQ(g_last_policy, SCHED_OTHER);
  EXPECT_NE(r.warning.find("thread 'alloc'"), std::string::npos) << r.warning;
  EXPECT_NE(r.warning.find("SCHED_OTHER"), std::string::npos) << r.warning;
  EXPECT_NE(r.warning.find("priority 80"), std::string::npos) << r.warning;
}

TEST(RtSetup, RefusedAffinityIsReportedNotSilent) {
  const RtOs os{&grant_sched, &refuse_affinity, &grant_lock};
  ThreadRtParams p;
  p.cpu = 1;
  p.prefault_stack_bytes = 0;
  const ThreadRtReport r = setup_this_thread("nmpc", p, os);
  EXPECT_FALSE(r.affinity_ok);
  EXPECT_TRUE(r.fifo_active);
  EXPECT_NE(r.warning.find("affinity to cpu 1"), std::string::npos) << r.warning;
}

TEST(RtSetup, GrantedRequestsGiveNoWarning) {
  const RtOs os{&grant_sched, &grant_affinity, &grant_lock};
  ThreadRtParams p;
  p.cpu = 0;
  p.prefault_stack_bytes = 64 * 1024;
  const ThreadRtReport r = setup_this_thread("nmpc", p, os);
  EXPECT_TRUE(r.fifo_active);
  EXPECT_EQ(r.priority, p.priority);
  EXPECT_EQ(r.stack_prefaulted_bytes, 64u * 1024u);
  EXPECT_TRUE(r.warning.empty()) << r.warning;
  EXPECT_EQ(g_last_policy, SCHED_FIFO);
}

TEST(RtSetup, RefusedMlockallWarns) {
  const RtOs os{&grant_sched, &grant_affinity, &refuse_lock};
  const ProcessRtReport r = setup_process(true, os);
  EXPECT_FALSE(r.memory_locked);
  EXPECT_NE(r.warning.find("mlockall"), std::string::npos);
  const ProcessRtReport off = setup_process(false, os);
  EXPECT_FALSE(off.memory_locked);
  EXPECT_TRUE(off.warning.empty());
}

// With the real OS: the thread either really runs SCHED_FIFO, or it runs SCHED_OTHER and
// says so. Never a silent failure.
TEST(RtSetup, RealOsEitherGrantsFifoOrWarnsAndRunsSchedOther) {
  ThreadRtReport r;
  int policy = -1;
  std::thread t([&] {
    ThreadRtParams p;
    p.priority = 10;
    p.cpu = 0;
    p.prefault_stack_bytes = 128 * 1024;
    r = setup_this_thread("probe", p);
    policy = current_policy();
  });
  t.join();
  if (r.fifo_active) {
    EXPECT_EQ(policy, SCHED_FIFO);
  } else {
    EXPECT_EQ(policy, SCHED_OTHER);
    EXPECT_NE(r.warning.find("SCHED_OTHER"), std::string::npos);
  }
}

// The real refusal path: a child process without privileges (uid nobody, RLIMIT_RTPRIO 0)
// asks for SCHED_FIFO; the kernel refuses and the thread ends up SCHED_OTHER with a warning.
TEST(RtSetup, UnprivilegedProcessIsRefusedByTheKernelAndFallsBack) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    rlimit rl{0, 0};
    setrlimit(RLIMIT_RTPRIO, &rl);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(10);
    ThreadRtParams p;
    p.priority = 50;
    p.prefault_stack_bytes = 0;
    const ThreadRtReport r = setup_this_thread("child", p);
    if (r.fifo_active) _exit(11);
    if (current_policy() != SCHED_OTHER) _exit(12);
    if (r.warning.find("SCHED_OTHER") == std::string::npos) _exit(13);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace omav::runtime
