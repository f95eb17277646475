// The output of a run (an explicit strategy, a counterstrategy, an analysis, a symbolic
// strategy's DDDMP dump), written as it is
// produced: memory does not grow with its size (docs/slugs.md, "The output file").
#pragma once

#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace gk {

/// A stream buffer over a file descriptor that fills a fixed buffer and writes it out with
/// write(2) whenever it is full. For a named OUTPUT it writes a temporary file next to it,
/// OUTPUT.part-PID (created on the first flush, or by commit() for an empty output), which
/// commit() fsyncs and renames onto OUTPUT; until then an existing OUTPUT is untouched. A buffer that
/// is destroyed without commit() removes its temporary file, and so do the out-of-memory exit
/// and SIGINT/SIGTERM/SIGHUP/SIGXFSZ (discard_partial_output()). With an empty path it writes to
/// standard output; an OUTPUT that is a device or a FIFO (/dev/stdout) is written in place,
/// and a symbolic link's target is replaced (the link stays).
///
/// A failed write makes overflow() fail, so the stream sets badbit; error() keeps its errno.
class OutputBuffer : public std::streambuf {
public:
    explicit OutputBuffer(const std::string& path);
    ~OutputBuffer() override;
    OutputBuffer(const OutputBuffer&) = delete;
    OutputBuffer& operator=(const OutputBuffer&) = delete;

    /// Flushes what is buffered, fsyncs and closes the temporary file and renames it onto OUTPUT (for
    /// standard output: flushes). Returns false, with error() set, if any step failed; the
    /// temporary file is then removed.
    bool commit();

    /// Removes the temporary file, if any, and drops what is buffered (the run failed).
    void discard();

    /// errno of the first failure (0: none).
    int error() const { return error_; }

protected:
    int overflow(int c) override;
    int sync() override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;

private:
    bool open_temporary();
    bool flush_buffer();
    bool write_all(const char* s, size_t n);

    std::string path_;       ///< OUTPUT; empty for standard output
    std::string temporary_;  ///< OUTPUT.part-PID once created
    int fd_ = -1;            ///< 1 for standard output
    int error_ = 0;
    bool done_ = false;      ///< committed or discarded
    bool direct_ = false;    ///< no temporary file: standard output, or OUTPUT is a device or FIFO
    std::vector<char> buffer_;
};

/// Removes the temporary output file of the run, if one exists (async-signal-safe: an
/// unlink(2) of a path stored when the file was created). Called by the out-of-memory exit
/// (resources.cpp) before _Exit, and by the signal handlers.
void discard_partial_output();

}  // namespace gk
