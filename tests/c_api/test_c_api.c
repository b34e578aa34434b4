/* The C API from a C program: handles, status codes, messages, recovery of plain arrays. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ban/ban.h"

static int failures = 0, checks = 0;
#define CHECK(cond)                                                            \
  do {                                                                         \
    ++checks;                                                                  \
    if (!(cond)) {                                                             \
      ++failures;                                                              \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                          \
  } while (0)

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: test_c_api MODEL.pt\n");
    return 2;
  }
  CHECK(strlen(ban_version()) > 0);

  /* A missing model file: an i/o error that names the path. */
  ban_recoverer* r = (ban_recoverer*)1;
  CHECK(ban_recoverer_open("/nonexistent/model.pt", &r) == BAN_ERROR_IO);
  CHECK(r == NULL);
  CHECK(strstr(ban_last_error(), "/nonexistent/model.pt") != NULL);
  CHECK(ban_recoverer_open(argv[1], NULL) == BAN_ERROR_ARGUMENT);

  CHECK(ban_recoverer_open(argv[1], &r) == BAN_OK);
  CHECK(r != NULL);
  const size_t J = ban_recoverer_joint_count(r);
  CHECK(J == 31);
  CHECK(ban_recoverer_joint_name(r, J) == NULL);
  CHECK(ban_recoverer_fps(r) == 30.0);

  /* A clip of 90 frames at 120 fps with the model's joints; joint 5 missing in frames 20..59. */
  const size_t F = 90;
  const char** names = malloc(J * sizeof *names);
  double* pos = malloc(F * J * 3 * sizeof *pos);
  double* out = malloc(F * J * 3 * sizeof *out);
  unsigned char* obs = malloc(F * J);
  for (size_t j = 0; j < J; ++j) names[j] = ban_recoverer_joint_name(r, j);
  for (size_t f = 0; f < F; ++f)
    for (size_t j = 0; j < J; ++j) {
      obs[f * J + j] = !(j == 5 && f >= 20 && f < 60);
      for (int a = 0; a < 3; ++a) pos[(f * J + j) * 3 + a] = 10.0 * sin(0.05 * f + j + a) + 3.0 * j + a;
    }
  size_t filled = 0;
  CHECK(ban_recover(r, F, J, names, 120.0, pos, obs, out, &filled) == BAN_OK);
  CHECK(filled == 40);
  int same = 1, finite = 1;
  for (size_t i = 0; i < F * J; ++i)
    for (int a = 0; a < 3; ++a) {
      if (!isfinite(out[i * 3 + a])) finite = 0;
      if (obs[i] && memcmp(&out[i * 3 + a], &pos[i * 3 + a], sizeof(double)) != 0) same = 0;
    }
  CHECK(same);
  CHECK(finite);

  /* Bad input gets a status and a message, never a crash. */
  memset(obs, 0, F * J);
  CHECK(ban_recover(r, F, J, names, 120.0, pos, obs, out, NULL) == BAN_ERROR_DATA);
  CHECK(strlen(ban_last_error()) > 0);
  memset(obs, 1, F * J);
  CHECK(ban_recover(r, 0, J, names, 120.0, pos, obs, out, NULL) == BAN_ERROR_ARGUMENT);
  CHECK(ban_recover(r, F, J, names, 0.0, pos, obs, out, NULL) == BAN_ERROR_DATA);
  CHECK(ban_recover(NULL, F, J, names, 120.0, pos, obs, out, NULL) == BAN_ERROR_ARGUMENT);
  names[3] = "tail";
  CHECK(ban_recover(r, F, J, names, 120.0, pos, obs, out, NULL) == BAN_ERROR_SKELETON);
  CHECK(strstr(ban_last_error(), "tail") != NULL);
  pos[7] = NAN;
  names[3] = ban_recoverer_joint_name(r, 3);
  CHECK(ban_recover(r, F, J, names, 120.0, pos, obs, out, NULL) == BAN_ERROR_DATA);
  CHECK(ban_recover_csv(r, "/nonexistent/in.csv", "/tmp/never-written.csv", 0) == BAN_ERROR_IO);

  /* Interpolation without a model: exact on a straight line. */
  {
    double p[5 * 3], o[5 * 3];
    unsigned char m[5] = {1, 0, 0, 1, 1};
    for (int f = 0; f < 5; ++f)
      for (int a = 0; a < 3; ++a) p[f * 3 + a] = 2.0 * f + a;
    CHECK(ban_interpolate("linear", 5, 1, p, m, o) == BAN_OK);
    CHECK(fabs(o[1 * 3 + 0] - 2.0) < 1e-12 && fabs(o[2 * 3 + 2] - 6.0) < 1e-12);
    CHECK(ban_interpolate("cubic", 5, 1, p, m, o) == BAN_ERROR_ARGUMENT);
  }

  ban_recoverer_close(r);
  ban_recoverer_close(NULL);
  free(names);
  free(pos);
  free(out);
  free(obs);
  printf("%d passed, %d failed\n", checks - failures, failures);
  return failures == 0 ? 0 : 1;
}
