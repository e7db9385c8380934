// `kata control` end to end: the kata binary, a child process, signs and sends commands
// over loopback UDP to the control port kata run wires (tools/kata/control_port) in this
// process: real clocks, real HMAC-SHA256, the key loaded from a real file by both sides.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/loop/spsc_queue.hpp"
#include "hal/net/udp_control_receiver.hpp"
#include "tests/hal/net/control_test_support.hpp"
#include "tests/tools/kata_command.hpp"
#include "tools/run/control_port.hpp"

namespace kata {
namespace {

std::vector<std::string> g_log;
void record_log(const char* line) noexcept { g_log.emplace_back(line); }

class KataControl : public ::testing::Test {
 protected:
  void SetUp() override {
    g_log.clear();
    dir_ = test::process_temp_dir("kata-control");
    key_path_ = write_key("control.key", "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n", 0600);
    cli::ControlPortOptions options;
    options.receiver.bind = {"127.0.0.1", 0};
    options.receiver.peers = {net::parse_control_peer("127.0.0.1")};
    options.receiver.log = record_log;
    options.key_path = key_path_;
    port_ = std::make_unique<cli::ControlPort>(options, net::deliver_to_queue(queue_));
    receiver_ = &port_->receiver();
    to_ = " --to udp:127.0.0.1:" + std::to_string(receiver_->bound_port()) + " ";
  }

  std::string write_key(const std::string& name, const std::string& hex, mode_t mode) {
    const std::string path = dir_ + "/" + name;
    std::filesystem::remove(path);
    std::ofstream(path) << hex;
    ::chmod(path.c_str(), mode);
    return path;
  }

  std::vector<KioskCommand> delivered() {
    std::vector<KioskCommand> out;
    KioskCommand command;
    while (queue_.try_pop(command)) out.push_back(command);
    return out;
  }

  std::string dir_;
  std::string key_path_;
  std::string to_;
  SpscQueue<KioskCommand> queue_{8};
  std::unique_ptr<cli::ControlPort> port_;
  net::UdpControlReceiver* receiver_ = nullptr;
};

TEST_F(KataControl, SignedCommandsAreAcceptedAndDelivered) {
  const test::CommandResult start = test::kata("control --key " + key_path_ + to_ + "start");
  ASSERT_EQ(start.exit_code, 0) << start.out;
  EXPECT_NE(start.out.find("sent 'start' to 127.0.0.1:" + std::to_string(receiver_->bound_port())), std::string::npos)
      << start.out;
  test::pump_until(*receiver_, 1);
  const test::CommandResult attract = test::kata("control --key " + key_path_ + to_ + "attract");
  ASSERT_EQ(attract.exit_code, 0) << attract.out;
  test::pump_until(*receiver_, 2);
  EXPECT_EQ(receiver_->counters().accepted, 2u);
  EXPECT_EQ(delivered(), (std::vector<KioskCommand>{KioskCommand::kStartSession, KioskCommand::kAttract}));
}

TEST_F(KataControl, AnotherKeyIsRefusedAsForged) {
  const std::string other = write_key("other.key", std::string(64, '7'), 0600);
  const test::CommandResult run = test::kata("control --key " + other + to_ + "start");
  ASSERT_EQ(run.exit_code, 0) << run.out << " (sending succeeds: UDP has no receipt)";
  test::pump_until(*receiver_, 1);
  EXPECT_EQ(receiver_->rejected(net::ControlRejection::kBadMac), 1u);
  EXPECT_TRUE(delivered().empty());
}

TEST_F(KataControl, AnotherSourceAddressIsRefusedAsUnknownPeer) {
  const test::CommandResult run = test::kata("control --key " + key_path_ + " --from 127.0.0.2:0" + to_ + "start");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  test::pump_until(*receiver_, 1);
  EXPECT_EQ(receiver_->rejected(net::ControlRejection::kUnknownPeer), 1u);
  EXPECT_TRUE(delivered().empty());
}

TEST_F(KataControl, RefusesAKeyFileOthersCanReadNamingIt) {
  const std::string open_key = write_key("open.key", std::string(64, 'a'), 0644);
  const test::CommandResult run = test::kata("control --key " + open_key + to_ + "start");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("control key " + open_key + ": mode 0644"), std::string::npos) << run.out;
  const test::CommandResult missing = test::kata("control --key " + dir_ + "/absent.key" + to_ + "start");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find(dir_ + "/absent.key: cannot open"), std::string::npos) << missing.out;
  test::pump_until(*receiver_, 0);
  EXPECT_EQ(test::events_of(receiver_->counters()), 0u) << "nothing was sent";
}

TEST_F(KataControl, ThePortRefusesToOpenWithABadKeyFile) {
  cli::ControlPortOptions options;
  options.receiver.bind = {"127.0.0.1", 0};
  options.key_path = write_key("group.key", std::string(64, 'b'), 0640);
  try {
    cli::ControlPort port(options, net::deliver_to_queue(queue_));
    ADD_FAILURE() << "opened with a group-readable key";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(options.key_path + ": mode 0640"), std::string::npos) << e.what();
  }
  options.key_path.clear();
  EXPECT_THROW(cli::ControlPort(options, net::deliver_to_queue(queue_)), std::invalid_argument);
}

TEST_F(KataControl, RefusesBadArgumentsAndExplainsItself) {
  const test::CommandResult help = test::kata("control --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--key"), std::string::npos);
  EXPECT_NE(help.out.find("start"), std::string::npos);
  const test::CommandResult jump = test::kata("control --key " + key_path_ + to_ + "jump");
  EXPECT_NE(jump.exit_code, 0);
  EXPECT_NE(jump.out.find("jump"), std::string::npos) << jump.out;
  const test::CommandResult bad_to = test::kata("control --key " + key_path_ + " --to 127.0.0.1:5 start");
  EXPECT_EQ(bad_to.exit_code, 2) << bad_to.out;  // a usage error
  EXPECT_NE(bad_to.out.find("--to '127.0.0.1:5': expected udp:HOST:PORT"), std::string::npos) << bad_to.out;
  const test::CommandResult bad_from = test::kata("control --key " + key_path_ + to_ + "--from 70000 start");
  EXPECT_EQ(bad_from.exit_code, 2) << bad_from.out;
  EXPECT_NE(bad_from.out.find("--from: '70000': port '70000' is not 0..65535"), std::string::npos) << bad_from.out;
  const test::CommandResult no_key = test::kata("control" + to_ + "start");
  EXPECT_NE(no_key.exit_code, 0);
  EXPECT_NE(no_key.out.find("--key"), std::string::npos) << no_key.out;
}

}  // namespace
}  // namespace kata
