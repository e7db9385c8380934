// The .deb, as CI would check it: built by CPack from this build tree, installed with
// dpkg, its files, its service user and its unit checked (systemd-analyze verify on the
// installed unit), then removed (dpkg -r: the conffile stays) and purged (dpkg --purge:
// everything gone, the user too). Installs into this machine, so it needs root; CI runs
// as root. Whatever fails, the teardown purges the package: the machine is left as found.
#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "hal/reactor/usb_transport.hpp"

namespace kata {
namespace {

namespace fs = std::filesystem;

struct Shell {
  int exit_code = -1;
  std::string out;
};

Shell sh(const std::string& command) {
  Shell r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> b{};
  std::size_t n = 0;
  while ((n = std::fread(b.data(), 1, b.size(), pipe)) > 0) r.out.append(b.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const char* kMaintainer = KATA_PACKAGE_MAINTAINER;  // tools/service/CMakeLists.txt

bool installed() {
  return sh("dpkg-query -W -f='${Status}' kata").out.find("install ok installed") != std::string::npos;
}
bool known_to_dpkg() {
  return sh("dpkg-query -W -f='${Status}' kata").exit_code == 0 &&
         sh("dpkg-query -W -f='${Status}' kata").out.find("not-installed") == std::string::npos;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class DebPackage : public ::testing::Test {
 protected:
  std::string work = fs::temp_directory_path() / ("kata-deb-" + std::to_string(::getpid()));

  void SetUp() override {
    if (::geteuid() != 0) {
      GTEST_SKIP() << "needs root: the test installs the .deb with dpkg -i into this machine and removes it "
                      "(CI runs as root); not run, not passed";
    }
    // A package named kata that this build did not make is someone's: leave it alone.
    if (known_to_dpkg() && sh("dpkg-query -W -f='${Maintainer}' kata").out != kMaintainer) {
      GTEST_SKIP() << "a package named kata from elsewhere is installed; not touching it";
    }
    purge();  // a run that died before its teardown
    fs::create_directories(work);
  }

  void TearDown() override {
    if (::geteuid() != 0) return;
    purge();
    std::error_code ignored;
    fs::remove_all(work, ignored);
  }

  static void purge() {
    if (known_to_dpkg()) sh("dpkg --purge kata");
  }

  // CPack's .deb from this build tree, into `work`: its path in `deb`.
  void build_deb(std::string& deb) const {
    const Shell built =
        sh("cd " + work + " && " KATA_CPACK " -G DEB --config " KATA_BUILD_DIR "/CPackConfig.cmake -B " + work);
    ASSERT_EQ(built.exit_code, 0) << built.out;
    for (const auto& e : fs::directory_iterator(work)) {
      if (e.path().extension() == ".deb") deb = e.path();
    }
    ASSERT_FALSE(deb.empty()) << built.out;
  }
};

TEST_F(DebPackage, BuildsInstallsVerifiesAndRemovesCleanly) {
  // ---- build, from this build tree
  std::string deb;
  ASSERT_NO_FATAL_FAILURE(build_deb(deb));
  const Shell fields = sh("dpkg-deb -f " + deb + " Package Depends Maintainer");
  EXPECT_NE(fields.out.find("Package: kata"), std::string::npos) << fields.out;
  // dpkg-shlibdeps named the libraries the binary links.
  for (const char* library : {"libc6", "libsystemd0", "libusb-1.0-0", "libtomlplusplus3", "adduser"}) {
    EXPECT_NE(fields.out.find(library), std::string::npos) << library << "\n" << fields.out;
  }
  const Shell contents = sh("dpkg-deb -c " + deb);
  EXPECT_EQ(contents.out.find("/include/"), std::string::npos) << "the library's headers are not the service's";

  // ---- install
  const Shell install = sh("dpkg -i " + deb);
  ASSERT_EQ(install.exit_code, 0) << install.out;
  ASSERT_TRUE(installed());
  for (const char* file :
       {"/usr/bin/kata", "/usr/lib/systemd/system/kata.service", "/usr/lib/udev/rules.d/60-kata.rules",
        "/usr/lib/sysusers.d/kata.conf", "/etc/kata/kata.toml", "/usr/share/doc/kata/service.md",
        "/usr/share/doc/kata/copyright", "/usr/share/doc/kata/changelog.gz", "/usr/share/man/man1/kata.1.gz"}) {
    EXPECT_TRUE(fs::exists(file)) << file;
  }
#if KATA_WITH_WEB
  for (const char* file : {"/usr/share/kata/web/index.html", "/usr/share/kata/web/kata-display.js"}) {
    EXPECT_TRUE(fs::exists(file)) << file;
  }
#endif
  const passwd* user = ::getpwnam("kata");
  ASSERT_NE(user, nullptr) << "no user kata after install";
  EXPECT_GT(user->pw_uid, 0u);
  EXPECT_LT(user->pw_uid, 1000u) << "not a system user";
  EXPECT_STREQ(user->pw_shell, "/usr/sbin/nologin");
  const group* kata_group = ::getgrnam("kata");
  ASSERT_NE(kata_group, nullptr);
  EXPECT_EQ(user->pw_gid, kata_group->gr_gid);
  struct stat config {};
  ASSERT_EQ(::stat("/etc/kata/kata.toml", &config), 0);
  EXPECT_EQ(config.st_mode & 0777, 0640u);
  EXPECT_EQ(config.st_uid, 0u);
  EXPECT_EQ(config.st_gid, kata_group->gr_gid);
  const std::string conffiles = sh("dpkg-query --showformat='${Conffiles}' -W kata").out;
  EXPECT_NE(conffiles.find("/etc/kata/kata.toml"), std::string::npos) << conffiles;

  // The unit names the installed binary and the installed configuration.
  const std::string unit = slurp("/usr/lib/systemd/system/kata.service");
  EXPECT_NE(unit.find("ExecStart=/usr/bin/kata run --config /etc/kata/kata.toml"), std::string::npos) << unit;
  // The udev rule is for hal/reactor's device id.
  char id[64];
  std::snprintf(id, sizeof id, "ATTR{idVendor}==\"%04x\", ATTR{idProduct}==\"%04x\", GROUP=\"kata\"",
                reactor::kDefaultReactorUsbId.vendor, reactor::kDefaultReactorUsbId.product);
  EXPECT_NE(slurp("/usr/lib/udev/rules.d/60-kata.rules").find(id), std::string::npos) << id;

  // The installed binary runs (its libraries resolved) and accepts the installed example.
  const Shell check = sh("/usr/bin/kata run --config /etc/kata/kata.toml --tables /etc/kata/kata.toml --check-config");
  EXPECT_EQ(check.exit_code, 0) << check.out;
  // systemd's own check of the installed unit: syntax, directives, the binary, the user.
  const Shell verify = sh("systemd-analyze verify /usr/lib/systemd/system/kata.service");
  EXPECT_EQ(verify.exit_code, 0) << verify.out;
  EXPECT_EQ(verify.out, "") << "systemd-analyze verify had something to say";
  const Shell security = sh("systemd-analyze security --offline=true /usr/lib/systemd/system/kata.service");
  EXPECT_EQ(security.exit_code, 0) << security.out;
  std::printf("systemd-analyze security: %s\n", security.out.substr(security.out.rfind("Overall")).c_str());

  // ---- remove: the files go, the conffile and the user stay
  const Shell remove = sh("dpkg -r kata");
  ASSERT_EQ(remove.exit_code, 0) << remove.out;
  for (const char* file :
       {"/usr/bin/kata", "/usr/lib/systemd/system/kata.service", "/usr/lib/udev/rules.d/60-kata.rules",
        "/usr/lib/sysusers.d/kata.conf", "/usr/share/doc/kata/service.md", "/usr/share/doc/kata/copyright"}) {
    EXPECT_FALSE(fs::exists(file)) << file << " left after dpkg -r";
  }
  EXPECT_TRUE(fs::exists("/etc/kata/kata.toml")) << "dpkg -r keeps a conffile";

  // ---- purge: nothing left
  const Shell purged = sh("dpkg --purge kata");
  ASSERT_EQ(purged.exit_code, 0) << purged.out;
  EXPECT_FALSE(known_to_dpkg());
  EXPECT_FALSE(fs::exists("/etc/kata"));
  EXPECT_FALSE(fs::exists("/var/lib/kata"));
  EXPECT_EQ(::getpwnam("kata"), nullptr) << "user kata left after purge";
  EXPECT_EQ(::getgrnam("kata"), nullptr) << "group kata left after purge";
}

// Debian's own checks of the package: lintian with no error and no warning (its
// informational tags, such as the hardening flags, are printed, not judged).
TEST_F(DebPackage, LintianFindsNoErrorAndNoWarning) {
  if (sh("command -v lintian").exit_code != 0) {
    GTEST_SKIP() << "lintian is not installed (tools/setup-debian.sh installs it); not run, not passed";
  }
  std::string deb;
  ASSERT_NO_FATAL_FAILURE(build_deb(deb));
  const Shell lintian = sh("lintian --tag-display-limit 0 --info " + deb);
  std::printf("%s", lintian.out.c_str());
  std::istringstream lines(lintian.out);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_NE(line.rfind("E: ", 0), 0u) << line;
    EXPECT_NE(line.rfind("W: ", 0), 0u) << line;
  }
  EXPECT_EQ(lintian.exit_code, 0) << lintian.out;
}

}  // namespace
}  // namespace kata
