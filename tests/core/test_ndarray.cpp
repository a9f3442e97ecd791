// ndarray: shape invariants, bounds-checked indexing, zero-copy Eigen views, conversions, and the
// type-checked access of any_ndarray.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "mbk/core/ndarray.hpp"

using mbk::index_t;
using mbk::ndarray;

TEST_CASE("ndarray holds product-of-shape elements in row-major order", "[ndarray]") {
  ndarray<double> a(std::vector<index_t>{2, 3, 4}, 1.5);
  CHECK(a.rank() == 3);
  CHECK(a.size() == 24);
  CHECK(a.extent(2) == 4);
  a({1, 2, 3}) = 7;
  CHECK(a.data()[23] == 7);  // last element in C order
  a({0, 1, 0}) = 3;
  CHECK(a.data()[4] == 3);
  CHECK_THROWS_AS(a({2, 0, 0}), mbk::invalid_argument);
  CHECK_THROWS_AS(a({0, 0}), mbk::invalid_argument);
  CHECK_THROWS_AS(a.extent(3), mbk::invalid_argument);
  CHECK(ndarray<float>(std::vector<index_t>{}).size() == 1);  // rank 0 holds one element
  CHECK(ndarray<float>(std::vector<index_t>{0, 5}).size() == 0);
  CHECK_THROWS_AS(ndarray<float>(std::vector<index_t>{-1}), mbk::invalid_argument);
  const index_t big = std::numeric_limits<index_t>::max() / 2;
  CHECK_THROWS_AS(ndarray<float>(std::vector<index_t>{big, big}), mbk::invalid_argument);
  CHECK_THROWS_AS(ndarray<int>(std::vector<index_t>{2, 2}, std::vector<int>(3)), mbk::invalid_argument);
}

TEST_CASE("ndarray storage: fill, copy from data, uninitialized", "[ndarray]") {
  // The storage's allocator skips zero-fill only for uninitialized(): the other constructors
  // still give the fill value or a copy of the data.
  const ndarray<std::int64_t> zeros(std::vector<index_t>{3, 5});
  for (auto v : zeros.data()) CHECK(v == 0);
  const std::vector<double> values = {1, 2, 3, 4, 5, 6};
  const ndarray<double> copied(std::vector<index_t>{2, 3}, values);
  CHECK(copied({1, 0}) == 4);
  CHECK(ndarray<double>(std::vector<index_t>{3, 2}, std::span<const double>(values)).data()[5] == 6);
  ndarray<float> u = ndarray<float>::uninitialized({4, 0, 2});
  CHECK(u.size() == 0);
  u = ndarray<float>::uninitialized({2, 2});
  CHECK(u.shape() == std::vector<index_t>{2, 2});
  CHECK(u.size() == 4);
  CHECK_THROWS_AS(ndarray<float>::uninitialized({-1}), mbk::invalid_argument);
  // cast() builds its result through uninitialized(): every element is written.
  const ndarray<float> f = copied.cast<float>();
  CHECK(f.shape() == copied.shape());
  CHECK(f({1, 2}) == 6.0f);
}

TEST_CASE("ndarray Eigen views share its memory", "[ndarray]") {
  ndarray<float> a(std::vector<index_t>{2, 3});
  auto m = a.matrix();
  m(1, 2) = 4;  // row-major: element 5
  CHECK(a.data()[5] == 4);
  CHECK(a.matrix().rows() == 2);
  CHECK(ndarray<float>(std::vector<index_t>{4}).matrix().cols() == 1);
  ndarray<float> t(std::vector<index_t>{2, 3, 4});
  CHECK_THROWS_AS(t.matrix(), mbk::invalid_argument);  // rank 3 needs an explicit grouping
  t.reshaped(6, 4)(5, 3) = 2;
  CHECK(t({1, 2, 3}) == 2);
  CHECK_THROWS_AS(t.reshaped(5, 5), mbk::invalid_argument);
  CHECK(t.vector().size() == 24);
  const Eigen::Matrix<double, 2, 2> e{{1, 2}, {3, 4}};
  const auto from = ndarray<double>::from_matrix(e);
  CHECK(from.shape() == std::vector<index_t>{2, 2});
  CHECK(from.data()[1] == 2);  // row-major copy of a column-major matrix
}

TEST_CASE("any_ndarray gives its array only as its own element type, casts on request", "[ndarray]") {
  ndarray<std::int32_t> i(std::vector<index_t>{3}, 0);
  i.data()[0] = -7;
  i.data()[2] = 1 << 30;
  const mbk::any_ndarray any = i;
  CHECK(any.type() == mbk::element_type::int32);
  CHECK(any.holds<std::int32_t>());
  CHECK(any.get<std::int32_t>() == i);
  CHECK_THROWS_WITH(any.get<double>(), Catch::Contains("int32") && Catch::Contains("expected float64"));
  const auto d = any.cast<double>();  // int32 -> float64 is exact
  CHECK(d.data()[0] == -7.0);
  CHECK(d.data()[2] == 1073741824.0);
  CHECK(mbk::size_of(mbk::element_type::int64) == 8);
  CHECK(mbk::to_string(mbk::element_type::float32) == "float32");
}
