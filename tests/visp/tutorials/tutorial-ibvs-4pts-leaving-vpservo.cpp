// tutorial-ibvs-4pts with a camera of 640 x 480 pixels, L-hat desired and a start turned by 70
// degrees about the optical axis, from which one of the four points leaves the image for a while
// (with L-hat current the image paths are nearly straight lines and no point leaves). A point is
// in the task only while it is inside the image, as a tracker would lose it: the task is made
// again from the points in view at every iteration (vpServo cannot remove a feature, and ViSP
// 3.5's kill() empties a task once only). Argument: the sampling time (default 0.040 s); it runs
// 8 s. It prints the twist of every iteration and, on stderr, when points leave or enter. Two
// files, which differ in the three lines marked "wvs:": tests/visp/tutorials/tutorial-ibvs-4pts-leaving-vpservo.cpp
// (vpServo) and its port with the weights, examples/visp/tutorial-ibvs-4pts-leaving.cpp; ctest
// runs both at two sampling times and compares their continuity. (With wvs::visp::Servo the task
// need not be made again: setVisible(i, false) leaves a point out without rebuilding the law.)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/vs/vpServo.h>

int main(int argc, char **argv)
{
  try {
    const double dt = argc > 1 ? std::atof(argv[1]) : 0.040;
    const unsigned int iterations = static_cast<unsigned int>(std::lround(8.0 / dt));
    const vpCameraParameters cam(800, 800, 320, 240);
    const unsigned int width = 640, height = 480;

    vpHomogeneousMatrix cdMo(0, 0, 0.75, 0, 0, 0);
    vpHomogeneousMatrix cMo(0.15, -0.1, 1., vpMath::rad(10), vpMath::rad(-10), vpMath::rad(70));

    vpPoint point[4];
    point[0].setWorldCoordinates(-0.1, -0.1, 0);
    point[1].setWorldCoordinates(0.1, -0.1, 0);
    point[2].setWorldCoordinates(0.1, 0.1, 0);
    point[3].setWorldCoordinates(-0.1, 0.1, 0);

    vpFeaturePoint p[4], pd[4];
    bool in_task[4] = {true, true, true, true};
    for (unsigned int i = 0; i < 4; i++) {
      point[i].track(cdMo);
      vpFeatureBuilder::create(pd[i], point[i]);
    }

    vpHomogeneousMatrix wMc, wMo;
    vpSimulatorCamera robot;
    robot.setSamplingTime(dt);
    robot.getPosition(wMc);
    wMo = wMc * cMo;

    for (unsigned int iter = 0; iter < iterations; iter++) {
      robot.getPosition(wMc);
      cMo = wMc.inverse() * wMo;
      bool inside[4];
      for (unsigned int i = 0; i < 4; i++) {
        point[i].track(cMo);
        vpFeatureBuilder::create(p[i], point[i]);
        double u = 0.0, v = 0.0;
        vpMeterPixelConversion::convertPoint(cam, point[i].get_x(), point[i].get_y(), u, v);
        inside[i] = u > 0 && u < width && v > 0 && v < height;
      }
      for (unsigned int i = 0; i < 4; i++) {
        if (inside[i] != in_task[i])
          std::cerr << "t = " << iter * dt << " s: point " << i << (inside[i] ? " enters" : " leaves") << std::endl;
        in_task[i] = inside[i];
      }
      vpServo task;
      task.setServo(vpServo::EYEINHAND_CAMERA);
      task.setInteractionMatrixType(vpServo::DESIRED);
      task.setLambda(0.5);
      for (unsigned int i = 0; i < 4; i++) {
        if (inside[i])
          task.addFeature(p[i], pd[i]);
      }
      vpColVector v = task.computeControlLaw();
      robot.setVelocity(vpRobot::CAMERA_FRAME, v);
      std::printf("%u %.17g %.17g %.17g %.17g %.17g %.17g\n", iter, v[0], v[1], v[2], v[3], v[4], v[5]);
    }
  } catch (const std::exception &e) {
    std::cerr << "Catch an exception: " << e.what() << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
