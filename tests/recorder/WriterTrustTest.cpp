// WriterTrust: which participant the recorder records as qrecoverd.
#include <gtest/gtest.h>

#include "tools/recorder/WriterTrust.hpp"

namespace qrecover::recorder {
namespace {

ParticipantGuid guid(std::uint8_t n) {
  ParticipantGuid g{};
  g[15] = n;
  return g;
}

WriterTrust trustExpecting(std::string hash) {
  return WriterTrust({.expected_config_hash = [hash] { return hash; },
                      .alive = [](int pid) { return pid == 100 || pid == 200; }});
}

TEST(WriterTrust, TheFirstInfoWithTheConfigHashAndALivePidIsTheDaemonUntilItGoes) {
  WriterTrust trust = trustExpecting("fnv1a64:1");
  EXPECT_FALSE(trust.onInfo(guid(1), "fnv1a64:2", 100));  // another configuration
  EXPECT_FALSE(trust.onInfo(guid(2), "fnv1a64:1", 999));  // no such process
  EXPECT_TRUE(trust.refused(guid(1)));
  EXPECT_FALSE(trust.hasDaemon());
  EXPECT_TRUE(trust.onInfo(guid(3), "fnv1a64:1", 100));
  EXPECT_TRUE(trust.isDaemon(guid(3)));
  EXPECT_TRUE(trust.onInfo(guid(3), "fnv1a64:1", 100));   // its Info_ again
  EXPECT_FALSE(trust.onInfo(guid(4), "fnv1a64:1", 200));  // a second "daemon" meanwhile
  EXPECT_TRUE(trust.isDaemon(guid(3)));
  EXPECT_FALSE(trust.isDaemon(guid(4)));
  trust.daemonGone();  // the next run
  EXPECT_FALSE(trust.isDaemon(guid(3)));
  EXPECT_TRUE(trust.onInfo(guid(5), "fnv1a64:1", 200));
  EXPECT_TRUE(trust.isDaemon(guid(5)));
}

TEST(WriterTrust, WithoutAnExpectedHashAnyLiveDaemonIsTaken) {
  WriterTrust trust = trustExpecting("");
  EXPECT_TRUE(trust.onInfo(guid(1), "fnv1a64:whatever", 100));
}

TEST(WriterTrust, DroppedSamplesAreCountedAndEachWriterSaidOnce) {
  WriterTrust trust = trustExpecting("");
  EXPECT_TRUE(trust.dropped(guid(7)));
  EXPECT_FALSE(trust.dropped(guid(7)));
  EXPECT_TRUE(trust.dropped(guid(8)));
  EXPECT_EQ(trust.droppedSamples(), 3U);
  EXPECT_EQ(trust.droppedWriters(), 2U);
  EXPECT_EQ(toHex(guid(0xab)), "000000000000000000000000000000ab");
}

TEST(WriterTrust, TheDaemonsSamplesBeforeItsInfoAreNoOtherWritersOnes) {
  WriterTrust trust = trustExpecting("fnv1a64:1");
  EXPECT_TRUE(trust.dropped(guid(3)));  // the daemon's first State_, ahead of its Info_
  EXPECT_FALSE(trust.dropped(guid(3)));
  EXPECT_TRUE(trust.dropped(guid(9)));  // a stranger
  EXPECT_TRUE(trust.onInfo(guid(3), "fnv1a64:1", 100));
  EXPECT_EQ(trust.droppedSamples(), 1U);
  EXPECT_EQ(trust.droppedWriters(), 1U);
  EXPECT_EQ(trust.droppedBeforeInfo(), 2U);
}

}  // namespace
}  // namespace qrecover::recorder
