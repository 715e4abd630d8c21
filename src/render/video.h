// --video: raw RGBA frames piped into ffmpeg (libx264, yuv420p), which writes an MP4 into a
// temporary file (made by io_out_open, handed to ffmpeg as an inherited descriptor) that is
// renamed when ffmpeg succeeds.
#pragma once

#include <stdbool.h>
#include <stddef.h>

typedef struct VideoOut VideoOut;

// the path of an executable ffmpeg on $PATH into path. Returns 0, or -1 with the reason.
int video_find_ffmpeg(char *path, size_t n, char *err, size_t errsz);

// check that file can be created where it is to go (before any work). Returns 0 or -1.
int video_check_output(const char *file, char *err, size_t errsz);

// start ffmpeg reading w x h RGBA frames at fps frames/s from a pipe. Returns NULL with
// the reason in err.
VideoOut *video_open(const char *ffmpeg, const char *file, int w, int h, double fps, char *err,
                     size_t errsz);

// the pipe's writing end: whole frames of w * h * 4 bytes, rows top first
int video_fd(const VideoOut *v);

// the ffmpeg command line, for messages
const char *video_command(const VideoOut *v);

// close the pipe and wait for ffmpeg. With keep, the video is renamed to its final name
// when ffmpeg succeeded; otherwise (or on failure) the temporary file is removed.
// Returns 0, or -1 with the reason in err. Frees v.
int video_close(VideoOut *v, bool keep, char *err, size_t errsz);
