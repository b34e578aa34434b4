/* libban's C API: opaque handles, status codes plus a message, no exceptions across the
 * boundary. Every function that can fail returns a ban_status; on failure ban_last_error()
 * returns a message naming the file and line where there is one (valid until the next libban
 * call on the same thread). */
#ifndef BAN_BAN_H
#define BAN_BAN_H

#include <stddef.h>

/* Exported from libban_core (built with hidden visibility). */
#if defined(__GNUC__) || defined(__clang__)
#define BAN_C_API __attribute__((visibility("default")))
#else
#define BAN_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ban_status {
  BAN_OK = 0,
  BAN_ERROR_PARSE = 1,      /* malformed input file */
  BAN_ERROR_SKELETON = 2,   /* unknown / missing / mismatched joints */
  BAN_ERROR_ARGUMENT = 3,   /* invalid argument */
  BAN_ERROR_IO = 4,         /* file cannot be read or written */
  BAN_ERROR_CHECKPOINT = 5, /* model file truncated, corrupt or foreign */
  BAN_ERROR_LIMIT = 6,      /* input beyond the documented limits */
  BAN_ERROR_DATA = 7,       /* unusable data: empty clip, nothing observed, NaN */
  BAN_ERROR_INTERNAL = 8,   /* a bug in libban */
  BAN_ERROR_UNKNOWN = 9     /* any other failure (e.g. out of memory) */
} ban_status;

typedef struct ban_recoverer ban_recoverer;

BAN_C_API const char* ban_version(void);
BAN_C_API const char* ban_last_error(void);
BAN_C_API const char* ban_status_name(ban_status status);

/* model_path NULL or "": the shipped default model. *out is NULL on failure. */
BAN_C_API ban_status ban_recoverer_open(const char* model_path, ban_recoverer** out);
BAN_C_API void ban_recoverer_close(ban_recoverer* recoverer);

BAN_C_API size_t ban_recoverer_joint_count(const ban_recoverer* recoverer);
/* NULL when index is out of range. */
BAN_C_API const char* ban_recoverer_joint_name(const ban_recoverer* recoverer, size_t index);
BAN_C_API double ban_recoverer_fps(const ban_recoverer* recoverer);

/* Fills a clip given as plain arrays:
 *   joint_names[joints]             names, matched to the model's joints
 *   positions[frames * joints * 3]  x, y, z per joint per frame (any unit)
 *   observed[frames * joints]       1 = observed, 0 = missing (its positions are ignored)
 * Writes every entry to out_positions (same layout; observed entries are copied bit for bit)
 * and the number of filled (frame, joint) samples to *filled (may be NULL). */
BAN_C_API ban_status ban_recover(ban_recoverer* recoverer, size_t frames, size_t joints, const char* const* joint_names,
                                 double fps, const double* positions, const unsigned char* observed,
                                 double* out_positions, size_t* filled);

/* Reads a damaged CSV, recovers it and writes out_csv atomically (nothing on failure). fps 0:
 * the file's "# fps=" comment. */
BAN_C_API ban_status ban_recover_csv(ban_recoverer* recoverer, const char* in_csv, const char* out_csv, double fps);

/* Linear or spline interpolation ("linear" | "spline") of the same arrays, without a model. */
BAN_C_API ban_status ban_interpolate(const char* method, size_t frames, size_t joints, const double* positions,
                                     const unsigned char* observed, double* out_positions);

#ifdef __cplusplus
}
#endif

#endif /* BAN_BAN_H */
