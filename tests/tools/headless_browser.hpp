#pragma once
// A real browser for the web display's tests: Debian's chromium-headless-shell (or
// chromium), started on a URL and driven over the DevTools protocol through
// --remote-debugging-pipe (JSON messages ended by '\0' on the child's fds 3 and 4), so
// a test reads the page's DOM and canvas and takes a screenshot as a user's browser
// renders them. No network port, no WebSocket client needed.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kata::test {

// The browser's executable, or "" when neither is installed (tools/setup-debian.sh
// installs chromium-headless-shell).
inline std::string headless_browser_path() {
  for (const char* candidate : {"/usr/bin/chromium-headless-shell", "/usr/bin/chromium"}) {
    if (::access(candidate, X_OK) == 0) return candidate;
  }
  return {};
}

class HeadlessBrowser {
 public:
  // Starts the browser on `url` in a window of width x height; throws std::runtime_error.
  HeadlessBrowser(const std::string& url, int width = 800, int height = 600) {
    const std::string path = headless_browser_path();
    if (path.empty()) throw std::runtime_error("no chromium-headless-shell or chromium installed");
    profile_ = (std::filesystem::temp_directory_path() /
                ("kata-browser-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++)))
                   .string();
    int to_browser[2], from_browser[2];
    if (::pipe2(to_browser, O_CLOEXEC) != 0 || ::pipe2(from_browser, O_CLOEXEC) != 0)
      throw std::runtime_error("pipe failed");
    const std::vector<std::string> args{path,
                                        "--headless",
                                        "--no-sandbox",
                                        "--disable-gpu",
                                        "--no-first-run",
                                        "--remote-debugging-pipe",
                                        "--user-data-dir=" + profile_,
                                        "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                                        url};
    pid_ = ::fork();
    if (pid_ == 0) {
      // fds 3 and 4 are the protocol's; stdout/stderr to /dev/null (the browser is chatty).
      // Moved up first: a pipe end may already be fd 3 or 4, and dup2 onto itself would
      // keep its close-on-exec.
      const int in = ::fcntl(to_browser[0], F_DUPFD, 10), out = ::fcntl(from_browser[1], F_DUPFD, 10);
      ::dup2(in, 3);
      ::dup2(out, 4);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      std::vector<char*> argv;
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(path.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(to_browser[0]);
    ::close(from_browser[1]);
    write_fd_ = to_browser[1];
    read_fd_ = from_browser[0];
    if (pid_ < 0) throw std::runtime_error("fork failed");
    // The page the browser opened: attach to it (flat sessions).
    const nlohmann::json targets = call("Target.getTargets", nlohmann::json::object(), false);
    for (const auto& target : targets["targetInfos"]) {
      if (target["type"] == "page") {
        session_ =
            call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}}, false)["sessionId"];
        break;
      }
    }
    if (session_.empty()) throw std::runtime_error("the browser opened no page");
  }
  ~HeadlessBrowser() {
    kill_now();
    std::error_code ignored;
    std::filesystem::remove_all(profile_, ignored);
  }
  HeadlessBrowser(const HeadlessBrowser&) = delete;
  HeadlessBrowser& operator=(const HeadlessBrowser&) = delete;

  // The value of a JavaScript expression in the page (returned by value).
  nlohmann::json evaluate(const std::string& expression) {
    const nlohmann::json result = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
    if (result.contains("exceptionDetails")) throw std::runtime_error("page: " + result["exceptionDetails"].dump());
    return result["result"].value("value", nlohmann::json());
  }
  // The text of the element with this id ("" when there is none).
  std::string text_of(const std::string& id) {
    const nlohmann::json v = evaluate("(document.getElementById('" + id + "') || {textContent: ''}).textContent");
    return v.is_string() ? v.get<std::string>() : std::string();
  }
  // Polls `expression` until it is true or `timeout` passes; whether it became true.
  // Until the page has loaded, an expression that throws counts as false.
  bool wait_for(const std::string& expression, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    const std::string guarded =
        "(() => { try { return (" + expression + ") === true; } catch (e) { return false; } })()";
    while (std::chrono::steady_clock::now() < end) {
      if (evaluate(guarded) == true) return true;
      ::usleep(100'000);
    }
    return false;
  }
  // A PNG screenshot of the page, base64 as the protocol gives it.
  std::string screenshot_base64() { return call("Page.captureScreenshot", {{"format", "png"}})["data"]; }

  // Ends the browser at once (a browser that goes away mid-stream).
  void kill_now() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (write_fd_ >= 0) ::close(write_fd_);
    if (read_fd_ >= 0) ::close(read_fd_);
    write_fd_ = read_fd_ = -1;
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  nlohmann::json call(const std::string& method, const nlohmann::json& params, bool in_session = true) {
    nlohmann::json message{{"id", ++next_id_}, {"method", method}, {"params", params}};
    if (in_session) message["sessionId"] = session_;
    const std::string text = message.dump() + '\0';
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(write_fd_, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("the browser's pipe closed");
      done += static_cast<std::size_t>(n);
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      // Every complete message buffered: the answer to this call, or an event to skip.
      for (std::size_t zero; (zero = buffer_.find('\0')) != std::string::npos;) {
        const nlohmann::json reply = nlohmann::json::parse(buffer_.substr(0, zero));
        buffer_.erase(0, zero + 1);
        if (reply.value("id", -1) != next_id_) continue;
        if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
        return reply["result"];
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error(method + ": no answer from the browser in 30 s");
      pollfd p{read_fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(read_fd_, chunk, sizeof chunk);
      if (n <= 0) throw std::runtime_error(method + ": the browser ended");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  pid_t pid_ = -1;
  int write_fd_ = -1;
  int read_fd_ = -1;
  int next_id_ = 0;
  std::string session_;
  std::string buffer_;
  std::string profile_;
};

}  // namespace kata::test
