// The streamed output of a run (see output.hpp).
#include "output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace gk {
namespace {

constexpr size_t kBufferBytes = 1 << 16;

// The temporary file that a failed or interrupted run must remove: a copy of its path made
// when it was created (the signal handlers read only these two).
char g_partial[4096 + 64];
volatile std::sig_atomic_t g_partial_armed = 0;

void on_signal(int sig) {
    discard_partial_output();
    std::signal(sig, SIG_DFL);
    std::raise(sig);  // ends the process as the signal would have
}

/// Stores `path` (shorter than g_partial) for discard_partial_output() and installs the signal
/// handlers (once per process). A signal the process inherited as ignored stays ignored
/// (nohup's SIGHUP; SIGXFSZ ignored, so that a write past the size limit fails with EFBIG
/// and is reported as a write error): the handler would end the process where it went on.
void arm(const std::string& path) {
    std::memcpy(g_partial, path.c_str(), path.size() + 1);
    g_partial_armed = 1;
    static bool installed = false;
    if (!installed) {
        // SIGXFSZ: a write past the file size limit (ulimit -f) ends the process by default.
        for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) {
            struct sigaction old;
            if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
            struct sigaction sa;
            std::memset(&sa, 0, sizeof sa);
            sa.sa_handler = on_signal;
            sigemptyset(&sa.sa_mask);
            sigaction(sig, &sa, nullptr);
        }
        installed = true;
    }
}

}  // namespace

void discard_partial_output() {
    if (!g_partial_armed) return;
    g_partial_armed = 0;
    unlink(g_partial);
}

OutputBuffer::OutputBuffer(const std::string& path) : path_(path), buffer_(kBufferBytes) {
    struct stat st;
    if (path_.empty()) {
        fd_ = STDOUT_FILENO;
        direct_ = true;
    } else if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
        direct_ = true;  // a device or a FIFO (/dev/stdout, /dev/null): written in place, as before
    } else if (::lstat(path_.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
        // A link to a regular file: the file it names is replaced (the link is kept, as when
        // the output was written through it).
        if (char* target = ::realpath(path_.c_str(), nullptr)) {
            path_ = target;
            std::free(target);
        }
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
}

OutputBuffer::~OutputBuffer() {
    if (!done_) discard();
}

bool OutputBuffer::open_temporary() {
    if (fd_ >= 0) return true;
    if (error_) return false;
    if (direct_) {
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd_ < 0) error_ = errno;
        return fd_ >= 0;
    }
    // OUTPUT.part-PID in OUTPUT's own directory (rename(2) is atomic only within one file
    // system); a leftover of the same name (a killed run whose PID came round again) is kept
    // and the next free suffix taken.
    const std::string base = path_ + ".part-" + std::to_string(static_cast<long>(getpid()));
    for (int k = 0; k < 1000; ++k) {
        const std::string name = k ? base + "-" + std::to_string(k) : base;
        if (name.size() >= sizeof g_partial) {
            error_ = ENAMETOOLONG;
            return false;
        }
        // Armed before the file exists, so that no signal can leave it behind.
        arm(name);
        const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            fd_ = fd;
            temporary_ = name;
            return true;
        }
        g_partial_armed = 0;  // not ours: never remove it
        if (errno != EEXIST) {
            error_ = errno;
            return false;
        }
    }
    error_ = EEXIST;
    return false;
}

bool OutputBuffer::write_all(const char* s, size_t n) {
    if (error_ || !open_temporary()) return false;
    while (n > 0) {
        const ssize_t w = ::write(fd_, s, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            error_ = errno;
            return false;
        }
        s += w;
        n -= static_cast<size_t>(w);
    }
    return true;
}

bool OutputBuffer::flush_buffer() {
    const size_t n = static_cast<size_t>(pptr() - pbase());
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return n == 0 || write_all(buffer_.data(), n);
}

int OutputBuffer::overflow(int c) {
    if (!flush_buffer()) return traits_type::eof();
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
    return c;
}

int OutputBuffer::sync() { return flush_buffer() ? 0 : -1; }

std::streamsize OutputBuffer::xsputn(const char* s, std::streamsize n) {
    const std::streamsize room = epptr() - pptr();
    if (n <= room) {
        std::memcpy(pptr(), s, static_cast<size_t>(n));
        pbump(static_cast<int>(n));
        return n;
    }
    if (!flush_buffer()) return 0;
    if (static_cast<size_t>(n) >= buffer_.size()) return write_all(s, static_cast<size_t>(n)) ? n : 0;
    std::memcpy(pptr(), s, static_cast<size_t>(n));
    pbump(static_cast<int>(n));
    return n;
}

bool OutputBuffer::commit() {
    done_ = true;
    bool ok = flush_buffer();
    if (path_.empty()) return ok;
    ok = ok && open_temporary();  // an empty output is an empty file
    if (direct_) {
        if (fd_ >= 0 && ::close(fd_) != 0 && ok) ok = false, error_ = errno;
        fd_ = -1;
        return ok;
    }
    if (fd_ >= 0) {
        // On disk before the rename: after a power cut OUTPUT is the old file or the whole new
        // one, never a renamed file whose blocks were not written yet.
        if (ok && ::fsync(fd_) != 0) ok = false, error_ = errno;
        if (::close(fd_) != 0 && ok) ok = false, error_ = errno;  // NFS, quotas: errors show at close
        fd_ = -1;
    }
    if (ok && std::rename(temporary_.c_str(), path_.c_str()) != 0) ok = false, error_ = errno;
    if (ok) {
        g_partial_armed = 0;  // it is OUTPUT now
        return true;
    }
    discard_partial_output();
    return false;
}

void OutputBuffer::discard() {
    done_ = true;
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    if (path_.empty()) return;
    if (fd_ >= 0) ::close(fd_);  // a device or a FIFO keeps what it was sent
    fd_ = -1;
    if (!temporary_.empty()) discard_partial_output();
}

}  // namespace gk
