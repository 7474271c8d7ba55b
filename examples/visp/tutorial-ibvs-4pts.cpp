// ViSP's tutorial-ibvs-4pts (tutorial/visual-servo/ibvs/, ViSP 3.5), rewritten: four points, an
// eye-in-hand camera on vpSimulatorCamera at 40 ms, L-hat current, lambda = 0.5, 150 iterations.
// It prints the twist of every iteration. Two files, which differ in the two lines marked "wvs:":
// tests/visp/tutorials/tutorial-ibvs-4pts-vpservo.cpp (vpServo) and its port to wvs::visp::Servo,
// examples/visp/tutorial-ibvs-4pts.cpp; ctest runs both and compares the twists.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <wvs/visp/servo.hpp>  // wvs: instead of <visp3/vs/vpServo.h>

int main()
{
  try {
    vpHomogeneousMatrix cdMo(0, 0, 0.75, 0, 0, 0);
    vpHomogeneousMatrix cMo(0.15, -0.1, 1., vpMath::rad(10), vpMath::rad(-10), vpMath::rad(50));

    vpPoint point[4];
    point[0].setWorldCoordinates(-0.1, -0.1, 0);
    point[1].setWorldCoordinates(0.1, -0.1, 0);
    point[2].setWorldCoordinates(0.1, 0.1, 0);
    point[3].setWorldCoordinates(-0.1, 0.1, 0);

    wvs::visp::Servo task;  // wvs: instead of vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT);
    task.setLambda(0.5);

    vpFeaturePoint p[4], pd[4];
    for (unsigned int i = 0; i < 4; i++) {
      point[i].track(cdMo);
      vpFeatureBuilder::create(pd[i], point[i]);
      point[i].track(cMo);
      vpFeatureBuilder::create(p[i], point[i]);
      task.addFeature(p[i], pd[i]);
    }

    vpHomogeneousMatrix wMc, wMo;
    vpSimulatorCamera robot;
    robot.setSamplingTime(0.040);
    robot.getPosition(wMc);
    wMo = wMc * cMo;

    for (unsigned int iter = 0; iter < 150; iter++) {
      robot.getPosition(wMc);
      cMo = wMc.inverse() * wMo;
      for (unsigned int i = 0; i < 4; i++) {
        point[i].track(cMo);
        vpFeatureBuilder::create(p[i], point[i]);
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
