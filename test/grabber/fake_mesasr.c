/* tricam — a stand-in for MESA's libMesaSR, for testing the SR4000 device without the camera or the vendor SDK.
 *
 * Our own code: it implements the SR_* entry points tricam resolves (signatures and enum values as declared in
 * grabber/src/mesa_library.h) and delivers a synthetic 176 × 144 frame:
 *   distance   d(r, c) = 1 m + 5 mm · c + 1 mm · (frame − 1), encoded as round(d / L · 0xFFFF) with the two
 *              reserved LSBs cleared (L = 150 m·MHz / f); pixel (0, 0) = 0 (invalid), (0, 1) = 0xFFF8 (saturated)
 *   amplitude  (1000 + r) << 2;   confidence 0xFFFF − r (only with AM_CONF_MAP, 0x100)
 *   SR_CoordTrfFlt  z = d, x = −(c − 88) / 250 · z, y = −(r − 72) / 250 · z   (SR axes: x left, y up)
 * Like the real library it reallocates its image buffers on SR_SetMode, so a caller that does not re-query
 * SR_GetImageList reads stale buffers that never change.
 * Test hooks: fake_mesasr_set(key, value) / fake_mesasr_get(key) — keys "fail_after" (SR_Acquire returns −1
 * after that many frames; 0 = never), "cols" (what SR_GetCols reports), "no_camera" (SR_OpenUSB finds none);
 * read-back keys "mode", "modulation", "integration_time", "timeout", "serial", "opened", "closed", "frames",
 * "device_string_buflen".
 * With FAKE_MESASR_OMIT_COORDTRF defined SR_CoordTrfFlt is left out (a library missing a symbol). */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define COLS 176
#define ROWS 144
#define NPIX (COLS * ROWS)
#define MAX_GENERATIONS 64

#pragma pack(push, 4)
typedef struct {
  int imgType, dataType;
  void* data;
  unsigned short width, height;
} ImgEntry;
#pragma pack(pop)

typedef struct CMesaDevice {
  int generation;
  unsigned short* buffers[MAX_GENERATIONS][3];
  ImgEntry list[3];
  int count;
} Cam;

static int g_fail_after, g_cols = COLS, g_no_camera;
static int g_mode, g_modulation = 1, g_integration_time, g_timeout, g_opened, g_closed, g_frames, g_buflen;
static unsigned g_serial;

int fake_mesasr_set(const char* key, int value) {
  if (!strcmp(key, "fail_after")) g_fail_after = value;
  else if (!strcmp(key, "cols")) g_cols = value;
  else if (!strcmp(key, "no_camera")) g_no_camera = value;
  else if (!strcmp(key, "reset")) {
    g_fail_after = 0, g_cols = COLS, g_no_camera = 0, g_mode = 0, g_modulation = 1, g_integration_time = 0;
    g_timeout = 0, g_opened = 0, g_closed = 0, g_frames = 0, g_buflen = 0, g_serial = 0;
  } else return -1;
  return 0;
}

int fake_mesasr_get(const char* key) {
  if (!strcmp(key, "mode")) return g_mode;
  if (!strcmp(key, "modulation")) return g_modulation;
  if (!strcmp(key, "integration_time")) return g_integration_time;
  if (!strcmp(key, "timeout")) return g_timeout;
  if (!strcmp(key, "serial")) return (int)g_serial;
  if (!strcmp(key, "opened")) return g_opened;
  if (!strcmp(key, "closed")) return g_closed;
  if (!strcmp(key, "frames")) return g_frames;
  if (!strcmp(key, "device_string_buflen")) return g_buflen;
  return -1;
}

static void allocate(Cam* cam) {
  const int n = (g_mode & 0x100) ? 3 : 2;
  const int types[3] = {0 /* IT_DISTANCE */, 1 /* IT_AMPLITUDE */, 8 /* IT_CONF_MAP */};
  if (cam->generation + 1 >= MAX_GENERATIONS) return;
  ++cam->generation;
  for (int i = 0; i < n; ++i) {
    cam->buffers[cam->generation][i] = (unsigned short*)calloc(NPIX, sizeof(unsigned short));
    cam->list[i].imgType = types[i];
    cam->list[i].dataType = 3; /* DT_USHORT */
    cam->list[i].data = cam->buffers[cam->generation][i];
    cam->list[i].width = COLS;
    cam->list[i].height = ROWS;
  }
  cam->count = n;
}

static int open_cam(Cam** out) {
  Cam* cam = (Cam*)calloc(1, sizeof(Cam));
  cam->generation = -1;
  allocate(cam);
  *out = cam;
  ++g_opened;
  return 1;
}

int SR_OpenUSB(Cam** cam, unsigned int serial) {
  g_serial = serial;
  if (g_no_camera) return 0;
  return open_cam(cam);
}

int SR_OpenETH(Cam** cam, const char* address) {
  (void)address;
  return open_cam(cam);
}

int SR_Close(Cam* cam) {
  if (!cam) return -1;
  for (int g = 0; g <= cam->generation; ++g)
    for (int i = 0; i < 3; ++i) free(cam->buffers[g][i]);
  free(cam);
  ++g_closed;
  return 0;
}

int SR_SetMode(Cam* cam, int mode) {
  g_mode = mode;
  allocate(cam);
  return 0;
}

unsigned int SR_GetRows(Cam* cam) { return cam ? ROWS : 0; }
unsigned int SR_GetCols(Cam* cam) { return cam ? (unsigned)g_cols : 0; }

int SR_GetImageList(Cam* cam, ImgEntry** list) {
  *list = cam->list;
  return cam->count;
}

int SR_SetTimeout(Cam* cam, int ms) {
  (void)cam;
  g_timeout = ms;
  return 0;
}

int SR_SetIntegrationTime(Cam* cam, unsigned char n) {
  (void)cam;
  g_integration_time = n;
  return 2; /* bytes written, as the real library returns */
}

int SR_SetModulationFrequency(Cam* cam, int f) {
  (void)cam;
  g_modulation = f;
  return 0;
}

int SR_GetDeviceString(Cam* cam, char* buf, int buflen) {
  (void)cam;
  g_buflen = buflen;
  const char* s = "VendorID:0x1ad2, ProductID:0x0075, Manufacturer:'MESA Imaging', Product:'fake SR4000'";
  if (buflen <= 0) return -1;
  strncpy(buf, s, (size_t)buflen - 1);
  buf[buflen - 1] = 0;
  return (int)strlen(buf);
}

unsigned int SR_ReadSerial(Cam* cam) { return cam ? 0x4000002fu : 0; }

int SR_GetVersion(unsigned short v[4]) {
  v[3] = 1, v[2] = 0, v[1] = 14, v[0] = 706;
  return 0;
}

static double range_m(void) {
  switch (g_modulation) {
    case 1: return 5.0;
    case 6: return 10.0;
    case 8: return 150.0 / 29.0;
    case 9: return 150.0 / 31.0;
    case 10: return 150.0 / 14.5;
    case 11: return 150.0 / 15.5;
    default: return 5.0;
  }
}

static double distance_m(int r, int c, int frame) {
  (void)r;
  return 1.0 + 0.005 * c + 0.001 * (frame - 1);
}

int SR_Acquire(Cam* cam) {
  const struct timespec frame_time = {0, 5 * 1000 * 1000};
  nanosleep(&frame_time, NULL);
  if (g_fail_after > 0 && g_frames >= g_fail_after) return -1;
  ++g_frames;
  unsigned short* d = cam->buffers[cam->generation][0];
  unsigned short* a = cam->buffers[cam->generation][1];
  unsigned short* q = cam->buffers[cam->generation][2];
  const double L = range_m();
  for (int r = 0; r < ROWS; ++r)
    for (int c = 0; c < COLS; ++c) {
      const int i = r * COLS + c;
      d[i] = (unsigned short)((unsigned)(distance_m(r, c, g_frames) / L * 65535.0 + 0.5) & ~3u);
      a[i] = (unsigned short)((1000 + r) << 2);
      if (q) q[i] = (unsigned short)(0xFFFF - r);
    }
  d[0] = 0;
  d[1] = 0xFFF8;
  return 2 * NPIX * 2; /* distance and amplitude only, as the real library counts */
}

#ifndef FAKE_MESASR_OMIT_COORDTRF
int SR_CoordTrfFlt(Cam* cam, float* x, float* y, float* z, int px, int py, int pz) {
  (void)cam;
  for (int r = 0; r < ROWS; ++r)
    for (int c = 0; c < COLS; ++c) {
      const int i = r * COLS + c;
      const double zz = distance_m(r, c, g_frames);
      *(float*)((char*)x + (size_t)i * px) = (float)(-(c - 88) / 250.0 * zz);
      *(float*)((char*)y + (size_t)i * py) = (float)(-(r - 72) / 250.0 * zz);
      *(float*)((char*)z + (size_t)i * pz) = (float)zz;
    }
  return 0;
}
#endif
