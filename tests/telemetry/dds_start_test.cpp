// What could stop qrecoverd's DDS telemetry from starting: another user's process holding the
// UDP ports of Cyclone's participant indices 0..9 on the loopback, and the CYCLONEDDS_URI that
// docs/TELEMETRY.md gives readers exported in the daemon's environment. The publisher starts
// whatever of these it meets.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "telemetry/DdsPublisher.hpp"
#include "tests/telemetry/PortSquatter.hpp"

namespace {

using namespace qrecover::telemetry;
using qrecover::testing::PortSquatter;

// A domain per test and process (one domain's configuration is set once per process).
std::uint32_t testDomain(std::uint32_t test) {
  return 20 + (static_cast<std::uint32_t>(getpid()) % 40) * 2 + test;
}

// Cyclone's default unicast ports of participant indices 0..9 on `domain`: 7400 + 250 domain
// + 10 + 2 index (discovery) and + 11 + 2 index (data).
std::vector<int> defaultIndexPorts(std::uint32_t domain) {
  std::vector<int> ports;
  for (int port = 7410; port <= 7429; ++port) {
    ports.push_back(port + 250 * static_cast<int>(domain));
  }
  return ports;
}

DdsPublisherOptions optionsOn(std::uint32_t domain) {
  DdsPublisherOptions options;
  options.domain_id = domain;
  options.interface = "lo";
  return options;
}

TEST(DdsStart, APublisherStartsWhileAnotherUserHoldsEveryDefaultParticipantIndexPort) {
  const std::uint32_t domain = testDomain(0);
  const PortSquatter squatter(defaultIndexPorts(domain));
  ASSERT_EQ(squatter.held(), 20U);
  std::string error;
  const auto publisher = DdsPublisher::create(optionsOn(domain), error);
  EXPECT_TRUE(publisher) << error;
}

// The reader configuration docs/TELEMETRY.md gave before the publisher had ports of its own.
constexpr const char* kFormerReaderUri =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex></Discovery></Domain></CycloneDDS>";

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

TEST(DdsStart, APublisherStartsWithTheFormerReaderUriOfTheDocsExported) {
  const ScopedEnv env("CYCLONEDDS_URI", kFormerReaderUri);
  std::string error;
  const auto publisher = DdsPublisher::create(optionsOn(testDomain(1)), error);
  EXPECT_TRUE(publisher) << error;
}

// The reader configuration docs/TELEMETRY.md gives now: the line `export CYCLONEDDS_URI='...'`.
std::string readerUriOfTheDocs() {
  std::ifstream in(std::string(QRECOVER_SOURCE_DIR) + "/docs/TELEMETRY.md");
  const std::string prefix = "export CYCLONEDDS_URI='";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0 && line.size() > prefix.size() + 1 && line.back() == '\'') {
      return line.substr(prefix.size(), line.size() - prefix.size() - 1);
    }
  }
  return {};
}

TEST(DdsStart, TheDocsGiveReadersTheReaderConfigurationOfTheTools) {
  EXPECT_EQ(readerUriOfTheDocs(), cycloneConfig("lo", DdsRole::kReader, ""));
}

TEST(DdsStart, APublisherAndAReaderStartWithTheReaderUriOfTheDocsExported) {
  ASSERT_FALSE(readerUriOfTheDocs().empty());
  const ScopedEnv env("CYCLONEDDS_URI", readerUriOfTheDocs());
  std::string error;
  const auto publisher = DdsPublisher::create(optionsOn(testDomain(2)), error);
  EXPECT_TRUE(publisher) << error;
  // qrecover-top and the recorder: the same function, the reader's role.
  const DdsParticipant reader(testDomain(3), "lo", DdsRole::kReader);
  EXPECT_TRUE(reader.ok()) << reader.error();
}

TEST(DdsDomain, AnInterfaceTheUserSelectsIsNotSelectedAgain) {
  const auto count = [](std::string config) {  // elements selecting an interface, any case
    std::transform(config.begin(), config.end(), config.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::size_t n = 0;
    for (std::size_t at = config.find("networkinterface "); at != std::string::npos;
         at = config.find("networkinterface ", at + 1)) {
      ++n;
    }
    return n;
  };
  EXPECT_EQ(count(cycloneConfig("lo", DdsRole::kPublisher, "")), 1U);
  EXPECT_EQ(count(cycloneConfig("lo", DdsRole::kPublisher, kFormerReaderUri)), 1U);
  // By address, in any case, in a file, in a list: still lo.
  EXPECT_EQ(count(cycloneConfig(
                "lo", DdsRole::kReader,
                "<Tracing><Verbosity>warning</Verbosity></Tracing>,<CycloneDDS><Domain><General>"
                "<Interfaces><networkinterface address='127.0.0.1' priority=\"default\"/>"
                "</Interfaces></General></Domain></CycloneDDS>")),
            1U);
  const std::string path = ::testing::TempDir() + "/dds-start-test-" + std::to_string(getpid());
  std::ofstream(path) << kFormerReaderUri << "\n";
  EXPECT_EQ(interfacesSelectedBy("file://" + path), std::vector<std::string>{"lo"});
  std::remove(path.c_str());
  // Another interface of the user's is kept beside ours, as are the user's other settings.
  const std::string both = cycloneConfig(
      "lo", DdsRole::kPublisher,
      "<General><Interfaces><NetworkInterface name=\"eth7\"/></Interfaces></General>");
  EXPECT_EQ(count(both), 2U);
  EXPECT_EQ(both.find("<General><Interfaces><NetworkInterface name=\"eth7\"/>"), 0U);
  EXPECT_EQ(interfacesSelectedBy("<NetworkInterfaceAddress> lo </NetworkInterfaceAddress>"),
            std::vector<std::string>{"lo"});
}

}  // namespace
