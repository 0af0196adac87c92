#include "optim/genome.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"

namespace vitruvian::optim {

Gene Gene::real(std::string name, double a, double b) {
  Gene g;
  g.name = std::move(name);
  g.type = Type::kFloat;
  g.a = a;
  g.b = b;
  return g;
}

Gene Gene::integer(std::string name, long a, long b) {
  Gene g = real(std::move(name), static_cast<double>(a), static_cast<double>(b));
  g.type = Type::kInteger;
  return g;
}

Gene Gene::set(std::string name, std::vector<std::string> elements) {
  Gene g;
  g.name = std::move(name);
  g.type = Type::kSet;
  g.a = 0.0;
  g.b = elements.empty() ? 0.0 : static_cast<double>(elements.size() - 1);
  g.elements = std::move(elements);
  return g;
}

GenomeCoding::GenomeCoding(std::vector<Gene> genes) : genes_(std::move(genes)) {
  require(!genes_.empty(), "genes", "a genome needs at least one gene");
  for (const auto& g : genes_) {
    const std::string field = "genes." + g.name;
    if (g.type == Gene::Type::kSet) {
      require(!g.elements.empty(), field.c_str(), "a set gene needs at least one element");
    } else {
      if (!std::isfinite(g.a) || !std::isfinite(g.b) || g.a > g.b)
        throw OptionError(field, "needs finite bounds with a <= b");
      if (g.type == Gene::Type::kInteger && (g.a != std::round(g.a) || g.b != std::round(g.b)))
        throw OptionError(field, "integer bounds must be whole numbers");
    }
  }
}

double GenomeCoding::encode(int i, double value) const {
  const Gene& g = gene(i);
  if (g.type == Gene::Type::kSet) {
    const double m = static_cast<double>(g.elements.size());
    if (m == 1) return 0.0;
    return value / (m - 1.0);  // Eq. 3.37 with the 0-based index i - 1
  }
  if (g.b == g.a) return 0.0;
  return (value - g.a) / (g.b - g.a);  // Eq. 3.32 / 3.34
}

double GenomeCoding::decode(int i, double coded) const {
  const Gene& g = gene(i);
  const double x = std::clamp(coded, 0.0, 1.0);
  switch (g.type) {
    case Gene::Type::kFloat:
      return x * (g.b - g.a) + g.a;  // Eq. 3.33
    case Gene::Type::kInteger:
      return std::floor(x * (g.b - g.a) + g.a + 0.5);  // Eq. 3.35
    case Gene::Type::kSet: {
      const double m = static_cast<double>(g.elements.size());
      return std::floor(x * (m - 1.0) + 1.0 + 0.5) - 1.0;  // Eq. 3.38, 0-based
    }
  }
  return x;
}

Eigen::RowVectorXd GenomeCoding::encode(ConstStateRef values) const {
  if (values.size() != size()) throw std::invalid_argument("GenomeCoding::encode: size mismatch");
  Eigen::RowVectorXd out(size());
  for (int i = 0; i < size(); ++i) out[i] = encode(i, values[i]);
  return out;
}

Eigen::RowVectorXd GenomeCoding::decode(ConstStateRef coded) const {
  if (coded.size() != size()) throw std::invalid_argument("GenomeCoding::decode: size mismatch");
  Eigen::RowVectorXd out(size());
  for (int i = 0; i < size(); ++i) out[i] = decode(i, coded[i]);
  return out;
}

StateMatrix GenomeCoding::decode_all(ConstStatesRef coded) const {
  StateMatrix out(coded.rows(), coded.cols());
  for (Eigen::Index r = 0; r < coded.rows(); ++r) out.row(r) = decode(coded.row(r));
  return out;
}

const std::string& GenomeCoding::element(int i, double decoded) const {
  const Gene& g = gene(i);
  if (g.type != Gene::Type::kSet)
    throw std::invalid_argument("GenomeCoding::element: not a set gene");
  const auto idx = static_cast<std::size_t>(std::clamp(decoded, 0.0, g.b));
  return g.elements[idx];
}

}  // namespace vitruvian::optim
