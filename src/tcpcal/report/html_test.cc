#include "tcpcal/report/html.h"

#include <gtest/gtest.h>

#include <random>

#include "tcpcal/report/testing/xml_check.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

// The inverse of Base64Encode, for the round trip.
std::string Base64Decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const size_t v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    buffer = buffer << 6 | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>(buffer >> bits & 0xFF);
    }
  }
  return out;
}

TEST(HtmlTest, EscapesMarkupAndControlCharacters) {
  EXPECT_EQ(EscapeHtml("<a href=\"x\">Tom & 'Jerry'</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
  EXPECT_EQ(EscapeHtml(std::string("a\x01"
                                   "b\tc\n",
                                   6)),
            "a\xEF\xBF\xBD"
            "b\tc\n");
  EXPECT_EQ(EscapeHtml("\xCF\x83 = 0.05 mm"), "\xCF\x83 = 0.05 mm");  // UTF-8 passes through
  // Whatever goes in, the escaped text is a valid XML text node and attribute value.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::string s;
    for (int k = 0; k < 40; ++k) s += static_cast<char>(rng() % 128);
    const std::string escaped = EscapeHtml(s);
    EXPECT_EQ(testing::XmlWellFormednessError("<p title=\"" + escaped + "\">" + escaped + "</p>"),
              "")
        << s;
  }
}

TEST(HtmlTest, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  std::string all;
  for (int c = 0; c < 256; ++c) all += static_cast<char>(c);
  EXPECT_EQ(Base64Decode(Base64Encode(all)), all);
}

TEST(HtmlTest, PngDataUriDecodesToTheSameImage) {
  cv::Mat image(17, 23, CV_8UC1);
  cv::randu(image, 0, 256);
  const std::string uri = PngDataUri(image);
  const std::string prefix = "data:image/png;base64,";
  ASSERT_EQ(uri.rfind(prefix, 0), 0u);
  const std::string png = Base64Decode(uri.substr(prefix.size()));
  const cv::Mat decoded =
      DecodeImage(std::span(reinterpret_cast<const uint8_t*>(png.data()), png.size()), "data URI");
  ASSERT_EQ(decoded.type(), CV_8UC1);
  ASSERT_EQ(decoded.size(), image.size());
  EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0);
}

TEST(HtmlTest, FormatFixed) {
  EXPECT_EQ(FormatFixed(165.53071, 4), "165.5307");
  EXPECT_EQ(FormatFixed(-0.00004, 4), "0.0000");
  EXPECT_EQ(FormatFixed(-0.00006, 4), "-0.0001");
  EXPECT_EQ(FormatFixed(std::nan(""), 2), "n/a");
}

TEST(XmlCheckTest, AcceptsWellFormedAndRejectsBrokenDocuments) {
  using testing::XmlWellFormednessError;
  EXPECT_EQ(XmlWellFormednessError("<!DOCTYPE html>\n<a x=\"1\" y='2'><b/><!-- c -->&#160;&amp;"
                                   "<c>t</c></a>\n"),
            "");
  for (const char* bad : {"<a><b></a></b>", "<a x=1></a>", "<a>&nbsp;</a>", "<a>1 < 2</a>", "<a>",
                          "<a></a><b></b>", "<a x=\"1\" x=\"2\"></a>", "text<a></a>", "<a>&</a>",
                          "<a x=\"<\"></a>", "<a x=\"1\"y=\"2\"></a>", ""}) {
    EXPECT_NE(XmlWellFormednessError(bad), "") << bad;
  }
}

}  // namespace
}  // namespace tcpcal
