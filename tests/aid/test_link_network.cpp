#include "skinaid/aid/link_network.hpp"

#include <gtest/gtest.h>

#include <random>

#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;

namespace {
LearningParams hand_learning() {
  LearningParams l;
  l.gamma = 0.5;
  l.eta = 0.2;
  l.epsilon = 1.0;
  l.reference_dt = 0.02;
  return l;
}
RatioParams hand_ratio() {
  RatioParams r;
  r.epsilon_k = 0.1;
  return r;
}
}  // namespace

TEST(LinkNetwork, Equations3To5ByHand) {
  skin::Connectivity all;
  LinkNetwork net(skinaid::testing::two_by_two(), all, hand_learning(), hand_ratio());
  ASSERT_EQ(net.n(), 2);
  ASSERT_EQ(net.m(), 2);
  ASSERT_EQ(net.q(), 2);
  EXPECT_EQ(net.taxel_target()[0], 0);
  EXPECT_EQ(net.taxel_target()[1], 1);
  Eigen::Vector2d c(2.0, 0.0), p(0.5, 0.25);
  ASSERT_EQ(net.evaluate(c, p), Status::kOk);
  EXPECT_DOUBLE_EQ(net.o()[0], 2.0);  // weights start at zero: only the collision term
  EXPECT_DOUBLE_EQ(net.o()[1], 0.0);
  EXPECT_DOUBLE_EQ(net.e()[0], 1.0 / 2.1);
  EXPECT_DOUBLE_EQ(net.e()[1], 10.0);
  ASSERT_EQ(net.learn(p, 0.02), Status::kOk);
  // dw = (gamma/m)(eta o_k p_j - eps w_kj) = 0.25 * 0.2 * o_k p_j
  EXPECT_NEAR(net.weight(0, 0), 0.05, 1e-15);
  EXPECT_NEAR(net.weight(0, 1), 0.025, 1e-15);
  EXPECT_EQ(net.weight(1, 0), 0.0);
  EXPECT_EQ(net.weight(1, 1), 0.0);
  c.setZero();
  p << 1.0, 0.0;
  ASSERT_EQ(net.evaluate(c, p), Status::kOk);
  EXPECT_NEAR(net.o()[0], 0.05, 1e-15);
  EXPECT_NEAR(net.e()[0], 1.0 / 0.15, 1e-12);
  ASSERT_EQ(net.learn(p, 0.02), Status::kOk);
  EXPECT_NEAR(net.weight(0, 0), 0.05 + 0.25 * (0.2 * 0.05 * 1.0 - 0.05), 1e-15);  // 0.04
  EXPECT_NEAR(net.weight(0, 1), 0.025 + 0.25 * (0.0 - 0.025), 1e-15);             // 0.01875
  EXPECT_NEAR(net.mean_weight(), (0.04 + 0.01875) / 4.0, 1e-15);
  // Half a reference step learns half as much.
  LinkNetwork half(skinaid::testing::two_by_two(), all, hand_learning(), hand_ratio());
  c << 2.0, 0.0;
  p << 0.5, 0.25;
  half.evaluate(c, p);
  half.learn(p, 0.01);
  EXPECT_NEAR(half.weight(0, 0), 0.025, 1e-15);
}

TEST(LinkNetwork, CoActivationRaisesExactlyTheConnectedWeights) {
  skin::Connectivity either;
  either.rule = skin::ConnectivityRule::kEither;
  LinkNetwork net(skinaid::testing::two_by_two(), either, hand_learning(), hand_ratio());
  ASSERT_TRUE(net.mask()(0, 0));
  ASSERT_FALSE(net.mask()(0, 1));
  ASSERT_FALSE(net.mask()(1, 0));
  ASSERT_FALSE(net.mask()(1, 1));
  const Eigen::Vector2d c(3.0, 3.0), p(1.0, 1.0);  // both collide, both sensors active
  for (int i = 0; i < 50; ++i) {
    net.evaluate(c, p);
    net.learn(p, 0.02);
  }
  EXPECT_GT(net.weight(0, 0), 0.1);
  EXPECT_EQ(net.weight(0, 1), 0.0);
  EXPECT_EQ(net.weight(1, 0), 0.0);
  EXPECT_EQ(net.weight(1, 1), 0.0);
  EXPECT_EQ(net.connected_pairs(), 1);
}

TEST(LinkNetwork, LearnedWeightsStopAtWMaxAndStillDecay) {
  // A long, hard contact: without a cap the weights keep growing; with learning.w_max they stop
  // there, the mean and the largest weight agree with the weights themselves, and forgetting
  // still lowers them once the contact ends.
  skin::Connectivity all;
  LearningParams capped = hand_learning();
  capped.w_max = 0.3;
  LinkNetwork free_net(skinaid::testing::two_by_two(), all, hand_learning(), hand_ratio());
  LinkNetwork net(skinaid::testing::two_by_two(), all, capped, hand_ratio());
  const Eigen::Vector2d c(50.0, 0.0), p(1.0, 0.5);
  for (int i = 0; i < 400; ++i) {
    free_net.evaluate(c, p);
    free_net.learn(p, 0.02);
    net.evaluate(c, p);
    net.learn(p, 0.02);
  }
  EXPECT_GT(free_net.weight(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(net.weight(0, 0), 0.3);
  EXPECT_DOUBLE_EQ(net.weight(0, 1), 0.3);
  EXPECT_DOUBLE_EQ(net.max_weight(), 0.3);
  const Eigen::MatrixXd w = net.weights();
  EXPECT_NEAR(net.mean_weight(), w.sum() / net.connected_pairs(), 1e-12);
  EXPECT_DOUBLE_EQ(net.max_weight(), w.maxCoeff());
  const Eigen::Vector2d none = Eigen::Vector2d::Zero();
  for (int i = 0; i < 10; ++i) {
    net.evaluate(none, p);
    net.learn(p, 0.02);
  }
  EXPECT_LT(net.weight(0, 0), 0.3);
}

TEST(LinkNetwork, WithoutCollisionsWeightsDecayMonotonicallyToZero) {
  // The shipped experiment-1 gripper link (22 inputs, all connected) with the shipped learning
  // parameters, which satisfy eta * m_conn * p_max^2 < eps.
  const skin::SkinLayout L = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp1.yaml"));
  const skin::LinkSkin& link = L.links[static_cast<std::size_t>(L.find_link("link5"))];
  LearningParams lp;
  ASSERT_LT(lp.eta * 22 * 1.0, 0.3);
  lp.epsilon = 0.3;
  LinkNetwork net(link, L.connectivity, lp, RatioParams{});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(net.n()), p(net.m());
  // Learn something first.
  c.setConstant(20.0);
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < net.m(); ++j) p[j] = u(rng);
    net.evaluate(c, p);
    net.learn(p, 0.02);
  }
  double prev = net.weights().norm();
  ASSERT_GT(prev, 0.01);
  c.setZero();
  for (int i = 0; i < 200000; ++i) {
    for (int j = 0; j < net.m(); ++j) p[j] = (i % 7 == 0) ? 1.0 : u(rng);  // saturated inputs too
    net.evaluate(c, p);
    net.learn(p, 0.02);
    if (i % 1000 == 0) {
      const double now = net.weights().norm();
      ASSERT_LE(now, prev) << "step " << i;
      prev = now;
    }
  }
  EXPECT_LT(net.weights().norm(), 1e-6 * 0.01);
  EXPECT_GE(net.weights().minCoeff(), 0.0);
}

TEST(LinkNetwork, UnstableParametersLetWeightsGrowWithoutCollisions) {
  // The negative control for the decay test: eta * m * p^2 > eps makes the weights grow.
  skin::Connectivity all;
  LearningParams lp = hand_learning();
  lp.eta = 2.0;  // 2 * 2 * 1 = 4 > eps = 1
  LinkNetwork net(skinaid::testing::two_by_two(), all, lp, hand_ratio());
  Eigen::MatrixXd w(2, 2);
  w << 0.1, 0.1, 0.1, 0.1;
  net.set_weights(w);
  const Eigen::Vector2d c(0, 0), p(1, 1);
  for (int i = 0; i < 20; ++i) {
    net.evaluate(c, p);
    net.learn(p, 0.02);
  }
  EXPECT_GT(net.weights().norm(), w.norm());
}

TEST(LinkNetwork, FrozenAndDisconnectedNeverChange) {
  skin::Connectivity either;
  either.rule = skin::ConnectivityRule::kEither;
  LinkNetwork net(skinaid::testing::two_by_two(), either, hand_learning(), hand_ratio());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(2, 2);
  w(0, 0) = 0.3;
  net.set_weights(w);
  const Eigen::Vector2d c(5, 5), p(1, 1);
  for (int i = 0; i < 100; ++i) net.evaluate(c, p);  // evaluate without learn: frozen
  EXPECT_EQ(net.weights(), w);
  Eigen::MatrixXd bad = w;
  bad(1, 1) = 0.2;  // excluded by the connectivity rule
  EXPECT_THROW(net.set_weights(bad), ConfigError);
  bad(1, 1) = -0.1;
  EXPECT_THROW(net.set_weights(bad), ConfigError);
  EXPECT_THROW(net.set_weights(Eigen::MatrixXd::Zero(3, 2)), ConfigError);
}

TEST(LinkNetwork, BadCallsReturnStatus) {
  skin::Connectivity all;
  LinkNetwork net(skinaid::testing::two_by_two(), all, hand_learning(), hand_ratio());
  const Eigen::Vector2d p(1, 1);
  EXPECT_EQ(net.learn(p, 0.02), Status::kNotReady);
  EXPECT_EQ(net.evaluate(Eigen::Vector3d::Zero(), p), Status::kSizeMismatch);
  ASSERT_EQ(net.evaluate(Eigen::Vector2d::Zero(), p), Status::kOk);
  EXPECT_EQ(net.learn(p, -1.0), Status::kInvalidArgument);
  EXPECT_EQ(net.learn(p, std::nan("")), Status::kInvalidArgument);
  EXPECT_EQ(net.learn(Eigen::Vector3d::Zero(), 0.02), Status::kSizeMismatch);
}

TEST(LinkNetwork, LongRunsStayExactDespiteTheLazyDiscount) {
  // The discount is a running scale factor; after it is renormalised the weights must equal a
  // direct evaluation of equation 4.
  skin::Connectivity all;
  LearningParams lp = hand_learning();
  lp.gamma = 1.0;  // a * eps = 0.5 per step: the scale underflows after ~500 steps
  LinkNetwork lazy(skinaid::testing::two_by_two(), all, lp, hand_ratio());
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(2, 2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d c(i % 50 == 0 ? 4.0 : 0.0, 0.0), p(u(rng), u(rng));
    lazy.evaluate(c, p);
    Eigen::Vector2d o = W * p;
    o[0] += c[0];
    ASSERT_NEAR((lazy.o() - o).norm(), 0.0, 1e-12 * (1 + o.norm())) << i;
    lazy.learn(p, 0.02);
    W += 0.5 * (lp.eta * o * p.transpose() - lp.epsilon * W);
  }
  EXPECT_NEAR((lazy.weights() - W).norm(), 0.0, 1e-12);
}
