// Offscreen rendering with VTK: the only translation unit that includes VTK headers.
// Points go to VTK without per-point calls: the interleaved xyz and rgb buffers are handed over zero-copy and
// all points form one VTK_POLY_VERTEX cell with 32-bit connectivity.
#include <tricam/view/render.h>

#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTypeInt32Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

VTK_MODULE_INIT(vtkRenderingOpenGL2);

namespace tricam::view {

struct OffscreenRenderer::Impl {
  int width, height;
  double point_size;
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
};

OffscreenRenderer::OffscreenRenderer(int width, int height, Rgb background, double point_size)
    : impl_(std::make_unique<Impl>()) {
  impl_->width = width;
  impl_->height = height;
  impl_->point_size = point_size;
  impl_->renderer->SetBackground(background.r / 255.0, background.g / 255.0, background.b / 255.0);
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetMultiSamples(0);
  impl_->window->AddRenderer(impl_->renderer);
  // The size takes effect only once the GL context exists (else VTK keeps half the Xvfb screen): create the
  // context with an empty scene, then size the window.
  impl_->window->SetSize(width, height);
  impl_->window->Render();
  impl_->window->SetSize(width, height);
}

OffscreenRenderer::~OffscreenRenderer() = default;

namespace {

/// A poly data over the caller's buffers (they must outlive it).
vtkSmartPointer<vtkPolyData> makePolyData(const PointSet& points) {
  const auto n = static_cast<vtkIdType>(points.size());
  if (n > std::numeric_limits<std::int32_t>::max() - 1) throw std::runtime_error("too many points for one cell");
  vtkNew<vtkFloatArray> xyz;
  xyz->SetNumberOfComponents(3);
  xyz->SetArray(const_cast<float*>(points.xyz.data()), 3 * n, /*save=*/1);
  vtkNew<vtkPoints> pts;
  pts->SetData(xyz);

  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetArray(const_cast<std::uint8_t*>(&points.rgb.data()->r), 3 * n, /*save=*/1);
  rgb->SetName("colours");

  vtkNew<vtkTypeInt32Array> offsets, connectivity;
  offsets->SetNumberOfValues(2);
  offsets->SetValue(0, 0);
  offsets->SetValue(1, static_cast<std::int32_t>(n));
  connectivity->SetNumberOfValues(n);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, 0);
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, connectivity);

  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(rgb);
  return poly;
}

void applyCamera(vtkCamera* cam, const CameraSetup& s) {
  cam->SetPosition(s.position.data());
  cam->SetFocalPoint(s.focal_point.data());
  cam->SetViewUp(s.view_up.data());
  cam->SetViewAngle(s.view_angle_deg);
  cam->SetWindowCenter(s.window_center_x, s.window_center_y);
}

}  // namespace

cv::Mat OffscreenRenderer::render(const PointSet& points, const CameraSetup& camera) {
  Impl& m = *impl_;
  m.renderer->RemoveAllViewProps();
  vtkSmartPointer<vtkPolyData> poly = makePolyData(points);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUsePointData();
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(static_cast<float>(m.point_size));
  actor->GetProperty()->SetLighting(false);  // exact colours
  actor->GetProperty()->SetAmbient(1.0);
  actor->GetProperty()->SetDiffuse(0.0);
  actor->GetProperty()->SetSpecular(0.0);
  m.renderer->AddActor(actor);

  applyCamera(m.renderer->GetActiveCamera(), camera);
  m.renderer->ResetCameraClippingRange();
  m.window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(m.window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();  // it would render (all points) once more
  grab->Update();
  vtkImageData* image = grab->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  if (dims[0] != m.width || dims[1] != m.height)
    throw std::runtime_error("VTK rendered " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                             " instead of " + std::to_string(m.width) + "x" + std::to_string(m.height));
  const auto* src = static_cast<const std::uint8_t*>(image->GetScalarPointer());
  cv::Mat out(m.height, m.width, CV_8UC3);
  for (int y = 0; y < m.height; ++y) {  // VTK's row 0 is the bottom; RGB → BGR
    const std::uint8_t* s = src + static_cast<std::size_t>(m.height - 1 - y) * m.width * 3;
    auto* d = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.width; ++x, s += 3, d += 3) {
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
    }
  }
  m.renderer->RemoveAllViewProps();  // the poly data references the caller's buffers
  return out;
}

}  // namespace tricam::view
