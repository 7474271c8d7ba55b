// ViSP's tutorial-boost-vs (tutorial-ibvs-4pts-plotter-continuous-gain-adaptive.cpp, ViSP 3.5),
// rewritten without the plotter and without the 100 ms wait per iteration: the scene of
// tutorial-ibvs-4pts, the adaptive gain lambda(0) = 4, lambda(inf) = 0.4, lambda'(0) = 30, and the
// smooth start of computeControlLaw(t), until |s - s*|^2 < 1e-4 (at most 1000 iterations).
// It prints the twist of every iteration. Two files, which differ in the two lines marked "wvs:":
// tests/visp/tutorials/tutorial-boost-vs-vpservo.cpp (vpServo) and its port to wvs::visp::Servo,
// examples/visp/tutorial-boost-vs.cpp; ctest runs both and compares the twists.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/vs/vpServo.h>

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

    vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT);

    vpAdaptiveGain lambda(4, 0.4, 30);
    task.setLambda(lambda);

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

    unsigned int iter = 0;
    while (iter < 1000) {
      robot.getPosition(wMc);
      cMo = wMc.inverse() * wMo;
      for (unsigned int i = 0; i < 4; i++) {
        point[i].track(cMo);
        vpFeatureBuilder::create(p[i], point[i]);
      }
      vpColVector v = task.computeControlLaw(iter * robot.getSamplingTime());
      robot.setVelocity(vpRobot::CAMERA_FRAME, v);
      std::printf("%u %.17g %.17g %.17g %.17g %.17g %.17g\n", iter, v[0], v[1], v[2], v[3], v[4], v[5]);

      if ((task.getError()).sumSquare() < 0.0001)
        break;
      iter++;
    }
    std::cerr << "Convergence in " << iter << " iterations" << std::endl;
  } catch (const std::exception &e) {
    std::cerr << "Catch an exception: " << e.what() << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
