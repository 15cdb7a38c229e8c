// tricam — the binding to MESA's libMesaSR (SR4000), loaded at run time with dlopen.
//
// MESA's headers are proprietary and not needed: the prototypes, enum values and the ImgEntry layout below are
// declared from the interface facts in shared/notes/sr4000.md §2–§3 (libMesaSR 1.0.14). Internal to
// tricam_grabber; the tests include it to exercise the binding against a fake library (test/grabber/fake_mesasr.c).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tricam {
namespace mesa {

/// The camera handle: a pointer to the library's CMesaDevice, opaque to us.
using SRCAM = struct CMesaDevice*;

/// `ModulationFrq` (definesSR.h order). SR4000-valid: 29/30/31 MHz (≈5 m) and 14.5/15/15.5 MHz (≈10 m).
enum ModulationFrq : int {
  MF_40MHz = 0, MF_30MHz = 1, MF_21MHz = 2, MF_20MHz = 3, MF_19MHz = 4, MF_60MHz = 5, MF_15MHz = 6,
  MF_10MHz = 7, MF_29MHz = 8, MF_31MHz = 9, MF_14_5MHz = 10, MF_15_5MHz = 11, MF_LAST = 12
};

/// `ImgEntry::ImgType` and `ImgEntry::DataType` values.
enum ImgType : int { IT_DISTANCE = 0, IT_AMPLITUDE = 1, IT_INTENSITY = 2, IT_SUM_DIFF = 7, IT_CONF_MAP = 8 };
enum DataType : int { DT_NONE = 0, DT_UCHAR = 1, DT_CHAR = 2, DT_USHORT = 3 };

/// One entry of SR_GetImageList. The 1.0.14-706 header packs it at 4 bytes: with pack(4) the array stride is
/// 20 bytes on LP64, not 24, so the packing is part of the ABI.
#pragma pack(push, 4)
struct ImgEntry {
  int imgType;   ///< ImgType
  int dataType;  ///< DataType
  void* data;
  unsigned short width, height;
};
#pragma pack(pop)
static_assert(sizeof(ImgEntry) == 4 + 4 + sizeof(void*) + 4, "ImgEntry must be packed at 4 bytes");

/// `AcquireMode` flags by name: the names the rig file's `devices.acquire_mode` accepts.
struct AcquireFlag {
  const char* name;
  int value;
};
inline constexpr AcquireFlag kAcquireFlags[] = {
    {"AM_COR_FIX_PTRN", 0x0001}, {"AM_MEDIAN", 0x0004},      {"AM_TOGGLE_FRQ", 0x0008},  {"AM_CONV_GRAY", 0x0010},
    {"AM_SW_ANF", 0x0020},       {"AM_RESERVED0", 0x0040},   {"AM_RESERVED1", 0x0080},   {"AM_CONF_MAP", 0x0100},
    {"AM_HW_TRIGGER", 0x0200},   {"AM_SW_TRIGGER", 0x0400},  {"AM_DENOISE_ANF", 0x0800}, {"AM_MEDIANCROSS", 0x1000},
    {"AM_NO_AMB", 0x2000}};
inline constexpr int AM_CONF_MAP = 0x0100;

/// The flag's value, or −1 for an unknown name.
int acquireFlag(const std::string& name);
/// The comma-separated list of flag names (for error messages).
std::string acquireFlagNames();

/// An SR4000 modulation frequency: its enum value and the library's non-ambiguity range (150 m·MHz / f).
struct Modulation {
  double mhz;
  ModulationFrq value;
  double range_m;
};
inline constexpr Modulation kSr4000Modulations[] = {{29.0, MF_29MHz, 150.0 / 29.0}, {30.0, MF_30MHz, 5.0},
                                                    {31.0, MF_31MHz, 150.0 / 31.0}, {14.5, MF_14_5MHz, 150.0 / 14.5},
                                                    {15.0, MF_15MHz, 10.0},         {15.5, MF_15_5MHz, 150.0 / 15.5}};
/// The SR4000 modulation for `mhz` (within 1e-6 MHz), or nullptr when the SR4000 does not support it.
const Modulation* findModulation(double mhz);

/** \brief libMesaSR's entry points, resolved with dlsym from a library opened with dlopen.
 *
 * The default names are `libmesasr.so.1` then `libmesasr.so` (MESA's libmesasr-dev package installs
 * `libmesasr.so.1.0.14`). Every function tricam calls must resolve, or the constructor throws naming it;
 * `SR_ReadSerial` and `SR_GetVersion` are optional (diagnostics only). */
class MesaLibrary {
 public:
  using OpenUSBFn = int (*)(SRCAM*, unsigned int serial);
  using OpenETHFn = int (*)(SRCAM*, const char* address);
  using CamIntFn = int (*)(SRCAM);
  using CamUIntFn = unsigned int (*)(SRCAM);
  using SetModeFn = int (*)(SRCAM, int mode);
  using GetImageListFn = int (*)(SRCAM, ImgEntry**);
  using SetTimeoutFn = int (*)(SRCAM, int ms);
  using CoordTrfFltFn = int (*)(SRCAM, float* x, float* y, float* z, int pitch_x, int pitch_y, int pitch_z);
  using SetIntegrationTimeFn = int (*)(SRCAM, unsigned char);
  using SetModulationFrequencyFn = int (*)(SRCAM, int /* ModulationFrq */);
  using GetDeviceStringFn = int (*)(SRCAM, char* buf, int buflen);
  using GetVersionFn = int (*)(unsigned short version[4]);

  /// Opens `path` (or, when empty, the default names). Throws DeviceError naming the library, dlerror()'s text
  /// and the package that provides it, or the first symbol that is missing.
  explicit MesaLibrary(const std::string& path = std::string());
  ~MesaLibrary();
  MesaLibrary(const MesaLibrary&) = delete;
  MesaLibrary& operator=(const MesaLibrary&) = delete;

  /// The file that was opened (as passed to dlopen).
  const std::string& path() const { return path_; }
  /// "1.0.14.706"-style version when SR_GetVersion exists, else empty.
  std::string version() const;

  OpenUSBFn OpenUSB = nullptr;
  OpenETHFn OpenETH = nullptr;
  CamIntFn Close = nullptr;
  SetModeFn SetMode = nullptr;
  CamIntFn Acquire = nullptr;
  CamUIntFn GetRows = nullptr;
  CamUIntFn GetCols = nullptr;
  GetImageListFn GetImageList = nullptr;
  SetTimeoutFn SetTimeout = nullptr;
  CoordTrfFltFn CoordTrfFlt = nullptr;
  SetIntegrationTimeFn SetIntegrationTime = nullptr;
  SetModulationFrequencyFn SetModulationFrequency = nullptr;
  GetDeviceStringFn GetDeviceString = nullptr;
  CamUIntFn ReadSerial = nullptr;  ///< optional
  GetVersionFn GetVersion = nullptr;  ///< optional

 private:
  void* handle_ = nullptr;
  std::string path_;
};

}  // namespace mesa
}  // namespace tricam
