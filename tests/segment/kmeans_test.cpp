#include <catch2/catch.hpp>

#include <vector>

#include "segment/segment_stages.h"

using namespace patchwave;

TEST_CASE("k-means splits two known 1-D groups, smooth first", "[segment][kmeans]") {
  const std::vector<double> data = {5.0, 0.1, 5.2, 0.0, 0.2, 5.1};
  const KMeansResult r = kmeans(data, 1, 2);
  CHECK(r.label == std::vector<uint8_t>{1, 0, 1, 0, 0, 1});
  REQUIRE(r.centre.size() == 2);
  CHECK(r.centre[0] == Approx(0.1));
  CHECK(r.centre[1] == Approx(5.1));
  CHECK(r.iterations <= 3);
}

TEST_CASE("k-means moves its centres from the extremes to the groups", "[segment][kmeans]") {
  // Starts at 0 and 20: 10.5 first goes to the high side (nearer 20 than 0), then the
  // centres move to 7.2 and 15.25 and it changes sides.
  const std::vector<double> data = {0, 9, 9, 9, 9, 10.5, 20};
  const KMeansResult r = kmeans(data, 1, 2);
  CHECK(r.label == std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 1});
  CHECK(r.centre[0] == Approx(46.5 / 6));
  CHECK(r.centre[1] == Approx(20.0));
  CHECK(r.iterations == 2);
  // A point exactly between the two centres stays with the lower one.
  const KMeansResult tie = kmeans({0, 1, 2}, 1, 2);
  CHECK(tie.label == std::vector<uint8_t>{0, 0, 1});
}

TEST_CASE("k-means with three clusters and in two dimensions", "[segment][kmeans]") {
  const std::vector<double> three = {9, 0, 4.9, 0.1, 9.1, 5, 0.2, 5.1, 8.9};
  const KMeansResult r = kmeans(three, 1, 3);
  CHECK(r.label == std::vector<uint8_t>{2, 0, 1, 0, 2, 1, 0, 1, 2});
  REQUIRE(r.centre.size() == 3);
  CHECK(r.centre[0] < r.centre[1]);
  CHECK(r.centre[1] < r.centre[2]);

  // 2-D: the group with the larger coordinate sum is the rougher.
  const std::vector<double> plane = {1, 1, 0, 0, 1.1, 0.9, 0.1, 0, 0.9, 1.0, 0, 0.1};
  const KMeansResult p = kmeans(plane, 2, 2);
  CHECK(p.label == std::vector<uint8_t>{1, 0, 1, 0, 1, 0});
  REQUIRE(p.centre.size() == 4);
  CHECK(p.centre[0] == Approx(0.1 / 3));
  CHECK(p.centre[3] == Approx(2.9 / 3));
}

TEST_CASE("k-means corner cases", "[segment][kmeans]") {
  const KMeansResult one = kmeans({1, 2, 6}, 1, 1);
  CHECK(one.label == std::vector<uint8_t>{0, 0, 0});
  CHECK(one.centre[0] == Approx(3.0));
  const KMeansResult same = kmeans({2, 2, 2, 2}, 1, 2);  // one cluster stays empty
  CHECK(same.label == std::vector<uint8_t>{0, 0, 0, 0});
  CHECK(kmeans({}, 1, 2).label.empty());
  // Same data, same answer; the order of the points does not change the groups.
  const std::vector<double> data = {0.3, 0.9, 0.35, 0.8, 0.1, 0.95, 0.5};
  const KMeansResult a = kmeans(data, 1, 2), b = kmeans(data, 1, 2);
  CHECK(a.label == b.label);
  const std::vector<double> reversed(data.rbegin(), data.rend());
  const KMeansResult c = kmeans(reversed, 1, 2);
  for (size_t i = 0; i < data.size(); ++i) CHECK(c.label[data.size() - 1 - i] == a.label[i]);
}
