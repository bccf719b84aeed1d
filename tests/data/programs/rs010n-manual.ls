/PROG  RS010N_M
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "antpath";
PROG_SIZE	= 0;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 99;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  ! antpath 1-95 of 95 ;
   2:  ! CNT100 if safe blend>=125mm ;
   3:  UFRAME_NUM=0 ;
   4:  UTOOL_NUM=1 ;
   5:L P[1] 250mm/sec FINE ;
   6:L P[2] 250mm/sec FINE ;
   7:L P[3] 250mm/sec FINE ;
   8:L P[4] 250mm/sec FINE ;
   9:L P[5] 250mm/sec FINE ;
  10:L P[6] 250mm/sec FINE ;
  11:L P[7] 250mm/sec FINE ;
  12:L P[8] 250mm/sec FINE ;
  13:L P[9] 250mm/sec FINE ;
  14:L P[10] 250mm/sec FINE ;
  15:L P[11] 250mm/sec FINE ;
  16:L P[12] 250mm/sec FINE ;
  17:L P[13] 250mm/sec FINE ;
  18:L P[14] 250mm/sec FINE ;
  19:L P[15] 250mm/sec FINE ;
  20:L P[16] 250mm/sec FINE ;
  21:L P[17] 250mm/sec FINE ;
  22:L P[18] 250mm/sec FINE ;
  23:L P[19] 250mm/sec FINE ;
  24:L P[20] 250mm/sec FINE ;
  25:L P[21] 250mm/sec FINE ;
  26:L P[22] 250mm/sec FINE ;
  27:L P[23] 250mm/sec FINE ;
  28:L P[24] 250mm/sec FINE ;
  29:L P[25] 250mm/sec FINE ;
  30:L P[26] 250mm/sec FINE ;
  31:L P[27] 250mm/sec FINE ;
  32:L P[28] 250mm/sec FINE ;
  33:L P[29] 250mm/sec FINE ;
  34:L P[30] 250mm/sec FINE ;
  35:L P[31] 250mm/sec FINE ;
  36:L P[32] 250mm/sec FINE ;
  37:L P[33] 250mm/sec FINE ;
  38:L P[34] 250mm/sec FINE ;
  39:L P[35] 250mm/sec FINE ;
  40:L P[36] 250mm/sec FINE ;
  41:L P[37] 250mm/sec FINE ;
  42:L P[38] 250mm/sec FINE ;
  43:L P[39] 250mm/sec FINE ;
  44:L P[40] 250mm/sec FINE ;
  45:L P[41] 250mm/sec FINE ;
  46:L P[42] 250mm/sec FINE ;
  47:L P[43] 250mm/sec FINE ;
  48:L P[44] 250mm/sec FINE ;
  49:L P[45] 250mm/sec FINE ;
  50:L P[46] 250mm/sec FINE ;
  51:L P[47] 250mm/sec FINE ;
  52:L P[48] 250mm/sec FINE ;
  53:L P[49] 250mm/sec FINE ;
  54:L P[50] 250mm/sec FINE ;
  55:L P[51] 250mm/sec FINE ;
  56:L P[52] 250mm/sec FINE ;
  57:L P[53] 250mm/sec FINE ;
  58:L P[54] 250mm/sec FINE ;
  59:L P[55] 250mm/sec FINE ;
  60:L P[56] 250mm/sec FINE ;
  61:L P[57] 250mm/sec FINE ;
  62:L P[58] 250mm/sec FINE ;
  63:L P[59] 250mm/sec FINE ;
  64:L P[60] 250mm/sec FINE ;
  65:L P[61] 250mm/sec FINE ;
  66:L P[62] 250mm/sec FINE ;
  67:L P[63] 250mm/sec FINE ;
  68:L P[64] 250mm/sec FINE ;
  69:L P[65] 250mm/sec FINE ;
  70:L P[66] 250mm/sec FINE ;
  71:L P[67] 250mm/sec FINE ;
  72:L P[68] 250mm/sec FINE ;
  73:L P[69] 250mm/sec FINE ;
  74:L P[70] 250mm/sec FINE ;
  75:L P[71] 250mm/sec FINE ;
  76:L P[72] 250mm/sec FINE ;
  77:L P[73] 250mm/sec FINE ;
  78:L P[74] 250mm/sec FINE ;
  79:L P[75] 250mm/sec FINE ;
  80:L P[76] 250mm/sec FINE ;
  81:L P[77] 250mm/sec FINE ;
  82:L P[78] 250mm/sec FINE ;
  83:L P[79] 250mm/sec FINE ;
  84:L P[80] 250mm/sec FINE ;
  85:L P[81] 250mm/sec FINE ;
  86:L P[82] 250mm/sec FINE ;
  87:L P[83] 250mm/sec FINE ;
  88:L P[84] 250mm/sec FINE ;
  89:L P[85] 250mm/sec FINE ;
  90:L P[86] 250mm/sec FINE ;
  91:L P[87] 250mm/sec FINE ;
  92:L P[88] 250mm/sec FINE ;
  93:L P[89] 250mm/sec FINE ;
  94:L P[90] 250mm/sec FINE ;
  95:L P[91] 250mm/sec FINE ;
  96:L P[92] 250mm/sec FINE ;
  97:L P[93] 250mm/sec FINE ;
  98:L P[94] 250mm/sec FINE ;
  99:L P[95] 250mm/sec FINE ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    425.000  mm,	Y =   -325.000  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    568.149  mm,	Y =   -474.791  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    571.540  mm,	Y =   -478.233  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    574.572  mm,	Y =   -480.954  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[5]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    575.701  mm,	Y =   -481.844  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[6]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    578.067  mm,	Y =   -483.474  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[7]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    579.284  mm,	Y =   -484.222  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[8]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    579.749  mm,	Y =   -484.495  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[9]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    580.527  mm,	Y =   -484.947  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[10]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    581.774  mm,	Y =   -485.667  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[11]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    583.745  mm,	Y =   -486.595  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[12]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    584.982  mm,	Y =   -487.118  mm,	Z =    324.995  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[13]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    587.631  mm,	Y =   -488.090  mm,	Z =    324.970  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[14]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    592.981  mm,	Y =   -489.764  mm,	Z =    324.890  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[15]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    633.561  mm,	Y =   -491.334  mm,	Z =    323.074  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[16]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    641.326  mm,	Y =   -491.528  mm,	Z =    322.713  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[17]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    711.331  mm,	Y =   -490.621  mm,	Z =    319.081  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[18]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    752.587  mm,	Y =   -489.966  mm,	Z =    316.924  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[19]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    756.221  mm,	Y =   -489.554  mm,	Z =    316.665  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[20]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    760.982  mm,	Y =   -488.759  mm,	Z =    316.276  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[21]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    764.142  mm,	Y =   -487.505  mm,	Z =    315.874  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[22]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    768.558  mm,	Y =   -485.570  mm,	Z =    315.277  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[23]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    770.741  mm,	Y =   -484.218  mm,	Z =    314.903  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[24]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    772.364  mm,	Y =   -483.179  mm,	Z =    314.617  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[25]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    773.958  mm,	Y =   -482.124  mm,	Z =    314.330  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[26]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    776.181  mm,	Y =   -480.299  mm,	Z =    313.857  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[27]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    781.850  mm,	Y =   -475.131  mm,	Z =    312.545  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[28]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    925.000  mm,	Y =   -325.000  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[29]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.299  mm,	Y =    186.418  mm,	Z =    358.650  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[30]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.567  mm,	Y =    189.287  mm,	Z =    359.111  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[31]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.742  mm,	Y =    191.532  mm,	Z =    359.464  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[32]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.822  mm,	Y =    192.972  mm,	Z =    359.682  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[33]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.948  mm,	Y =    195.856  mm,	Z =    360.113  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[34]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.991  mm,	Y =    197.295  mm,	Z =    360.323  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[35]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    980.004  mm,	Y =    200.260  mm,	Z =    360.739  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[36]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.982  mm,	Y =    203.002  mm,	Z =    361.116  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[37]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.875  mm,	Y =    205.902  mm,	Z =    361.496  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[38]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.566  mm,	Y =    211.384  mm,	Z =    362.189  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[39]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    979.096  mm,	Y =    215.335  mm,	Z =    362.632  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[40]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    978.815  mm,	Y =    217.621  mm,	Z =    362.886  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[41]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    978.189  mm,	Y =    222.188  mm,	Z =    363.379  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[42]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    977.666  mm,	Y =    224.890  mm,	Z =    363.635  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[43]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    976.726  mm,	Y =    229.411  mm,	Z =    364.050  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[44]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    976.026  mm,	Y =    232.042  mm,	Z =    364.257  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[45]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    975.045  mm,	Y =    235.601  mm,	Z =    364.528  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[46]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    974.537  mm,	Y =    237.380  mm,	Z =    364.660  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[47]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    973.832  mm,	Y =    239.585  mm,	Z =    364.806  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[48]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    973.112  mm,	Y =    241.782  mm,	Z =    364.947  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[49]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    972.507  mm,	Y =    243.536  mm,	Z =    365.053  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[50]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    971.248  mm,	Y =    247.015  mm,	Z =    365.250  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[51]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    970.174  mm,	Y =    249.590  mm,	Z =    365.363  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[52]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.453  mm,	Y =    251.301  mm,	Z =    365.436  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[53]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    875.000  mm,	Y =    475.000  mm,	Z =    375.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[54]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1191.798  mm,	Y =    -26.221  mm,	Z =    467.212  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[55]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1192.702  mm,	Y =    -27.688  mm,	Z =    467.493  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[56]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1193.829  mm,	Y =    -29.525  mm,	Z =    467.848  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[57]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1194.936  mm,	Y =    -31.366  mm,	Z =    468.215  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[58]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1196.011  mm,	Y =    -33.226  mm,	Z =    468.607  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[59]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1196.224  mm,	Y =    -33.598  mm,	Z =    468.687  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[60]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1197.491  mm,	Y =    -35.839  mm,	Z =    469.174  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[61]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1198.317  mm,	Y =    -37.341  mm,	Z =    469.512  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[62]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1199.459  mm,	Y =    -39.472  mm,	Z =    470.006  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[63]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1200.060  mm,	Y =    -40.605  mm,	Z =    470.273  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[64]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1200.845  mm,	Y =    -42.122  mm,	Z =    470.639  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[65]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1202.565  mm,	Y =    -45.528  mm,	Z =    471.481  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[66]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1203.306  mm,	Y =    -47.060  mm,	Z =    471.877  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[67]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1204.374  mm,	Y =    -49.370  mm,	Z =    472.498  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[68]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1205.078  mm,	Y =    -50.912  mm,	Z =    472.917  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[69]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1206.158  mm,	Y =    -53.303  mm,	Z =    473.572  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[70]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1207.475  mm,	Y =    -56.370  mm,	Z =    474.447  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[71]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1208.727  mm,	Y =    -59.492  mm,	Z =    475.383  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[72]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1210.563  mm,	Y =    -64.183  mm,	Z =    476.810  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[73]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1212.187  mm,	Y =    -68.917  mm,	Z =    478.365  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[74]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1213.234  mm,	Y =    -72.077  mm,	Z =    479.422  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[75]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1213.738  mm,	Y =    -73.652  mm,	Z =    479.957  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[76]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1214.685  mm,	Y =    -76.824  mm,	Z =    481.070  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[77]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1216.008  mm,	Y =    -81.590  mm,	Z =    482.791  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[78]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1217.520  mm,	Y =    -87.844  mm,	Z =    485.162  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[79]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1218.225  mm,	Y =    -91.027  mm,	Z =    486.401  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[80]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.080  mm,	Y =    -95.755  mm,	Z =    488.338  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[81]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.599  mm,	Y =    -98.942  mm,	Z =    489.671  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[82]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.060  mm,	Y =   -102.122  mm,	Z =    491.031  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[83]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.276  mm,	Y =   -103.708  mm,	Z =    491.716  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[84]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.602  mm,	Y =   -106.499  mm,	Z =    492.948  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[85]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.854  mm,	Y =   -108.872  mm,	Z =    494.009  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[86]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.926  mm,	Y =   -109.663  mm,	Z =    494.369  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[87]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.253  mm,	Y =   -113.621  mm,	Z =    496.184  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[88]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.375  mm,	Y =   -115.984  mm,	Z =    497.304  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[89]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.447  mm,	Y =   -117.559  mm,	Z =    498.056  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[90]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.477  mm,	Y =   -118.341  mm,	Z =    498.432  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[91]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.492  mm,	Y =   -118.735  mm,	Z =    498.621  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[92]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.507  mm,	Y =   -119.128  mm,	Z =    498.811  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[93]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.564  mm,	Y =   -121.092  mm,	Z =    499.764  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[94]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1221.574  mm,	Y =   -121.484  mm,	Z =    499.955  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[95]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1225.000  mm,	Y =   -275.000  mm,	Z =    575.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
/END
